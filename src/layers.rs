//! The layers of DESIGN.md, checked on the source: what each module may import.
//!
//! - the bus imports nothing of the project but itself;
//! - the wire types import only the bus, themselves, serde (and schemars, whose derive gives
//!   each a JSON schema) and std;
//! - a core (a file of a domain module that is not its node) imports no bus, wire type, cell
//!   runner or command line; the kinematics import nothing but themselves;
//! - a node (a domain file that talks to the bus) imports the node trait (`node_kind`), not
//!   the cell runner that lists the nodes, and no other domain's node;
//! - a domain's command line (`cli.rs`, `cli/`) sits on top and may use anything.

use std::path::{Path, PathBuf};

const DOMAINS: &[&str] = &["adaptive", "arm", "hand", "hsm", "kinematics", "sim", "speech", "vision", "diag"];
/// Files of a domain that are its node: the adapters between its core and the bus.
const NODE_FILES: &[&str] = &[
    "adaptive/node.rs",
    "arm/node.rs",
    "diag/node.rs",
    "diag/bench.rs",
    "hand/node.rs",
    "hand/bus_sim.rs",
    "hsm/node.rs",
    "sim/bus_adapter.rs",
    "speech/node.rs",
    "vision.rs",
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The project modules a file names (`crate::X`), outside comments and test modules.
fn crate_imports(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let code = line.trim_start();
        if code.starts_with("#[cfg(test)]") {
            break;
        }
        if code.starts_with("//") {
            continue;
        }
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            let after = &rest[at + "crate::".len()..];
            let name: String = after.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            let path: String =
                after.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':').collect();
            out.push((i + 1, format!("{name}|{path}")));
            rest = &after[name.len()..];
        }
    }
    out
}

/// External crates a file uses (`use X::` at the top of a line).
fn external_uses(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .take_while(|(_, l)| !l.trim_start().starts_with("#[cfg(test)]"))
        .filter_map(|(i, l)| {
            let l = l.trim_start().strip_prefix("pub ").unwrap_or(l.trim_start());
            let rest = l.strip_prefix("use ")?;
            let name: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            Some((i + 1, name))
        })
        .collect()
}

#[test]
fn modules_import_only_what_their_layer_allows() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut problems = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
        // The command line of a domain (`kinematics/cli.rs`, `adaptive/cli/`) is the top layer.
        let is_cli = rel.ends_with("/cli.rs") || rel.contains("/cli/");
        if rel == "layers.rs" || rel.ends_with("golden.rs") || is_cli {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        let top = rel.split(['/', '.']).next().unwrap_or_default().to_string();
        let is_node = NODE_FILES.contains(&rel.as_str());
        for (line, import) in crate_imports(&text) {
            let (module, path) = import.split_once('|').unwrap();
            let bad = match top.as_str() {
                "bus" => module != "bus",
                "wire" => !matches!(module, "bus" | "wire" | "wire_messages" | "wire_skill"),
                "kinematics" => module != "kinematics",
                d if DOMAINS.contains(&d) && !is_node => {
                    matches!(module, "bus" | "wire" | "cell" | "cli" | "launch")
                }
                d if DOMAINS.contains(&d) => {
                    // A node may use the bus, the wire types, the node trait and any core, but
                    // not the cell runner (which lists the nodes) nor another domain's node.
                    module == "cell"
                        || module != d
                            && (NODE_FILES.iter().any(|n| {
                                let m = n.trim_end_matches(".rs").replace('/', "::");
                                path == m || path.starts_with(&format!("{m}::"))
                            }) || module == "vision")
                }
                _ => false,
            };
            if bad {
                problems.push(format!("src/{rel}:{line}: `crate::{path}` crosses a layer"));
            }
        }
        if top == "wire" {
            for (line, krate) in external_uses(&text) {
                if !matches!(krate.as_str(), "std" | "serde" | "crate" | "super" | "self") {
                    problems.push(format!("src/{rel}:{line}: the wire layer uses `{krate}`"));
                }
            }
        }
    }
    assert!(files.len() > 50, "read only {} files under {}", files.len(), src.display());
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_check_sees_a_crossing() {
    let imports =
        crate_imports("use crate::hand::node::HandNode;\n// crate::sim::x\nlet a = crate::bus::keys::topic;");
    assert_eq!(
        imports,
        vec![(1, "hand|hand::node::HandNode".to_string()), (3, "bus|bus::keys::topic".to_string())]
    );
}
