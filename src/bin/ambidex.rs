fn main() {
    std::process::exit(ambidex::cli::main());
}
