//! Golden bytes of every wire type: `golden.json` beside this file holds, per
//! `<type name>@<schema version>`, a sample value as JSON and the bytes it encodes to. A change
//! of a type's layout changes its bytes, and the test fails until the type's schema version is
//! bumped and a sample for the new version is added. New entries are written with their `hex`
//! set to `null`; `AMBIDEX_BLESS_WIRE=1 cargo test --lib wire::golden` fills in the bytes of
//! those (it never rewrites an existing entry).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::bus::registry::Registry;

#[derive(Debug, Serialize, Deserialize)]
struct Golden {
    json: serde_json::Value,
    hex: Option<String>,
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn golden_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src/wire/golden.json")
}

fn load() -> BTreeMap<String, Golden> {
    serde_json::from_str(&std::fs::read_to_string(golden_path()).unwrap()).unwrap()
}

/// What does not match between `registry` and `golden`; with `bless`, entries without bytes
/// get them (and `true` is returned with the problems).
fn check(registry: &Registry, golden: &mut BTreeMap<String, Golden>, bless: bool) -> (Vec<String>, bool) {
    let mut problems = Vec::new();
    let mut blessed = false;
    for t in registry.types() {
        let key = format!("{}@{}", t.name, t.schema_version);
        let Some(g) = golden.get_mut(&key) else {
            problems.push(format!("{key}: no golden sample; add one to src/wire/golden.json (hex: null)"));
            continue;
        };
        let bytes = match t.encode_json(g.json.clone()) {
            Ok(b) => b,
            Err(e) => {
                problems.push(format!(
                    "{key}: the sample no longer fits the type ({e}): bump its schema version"
                ));
                continue;
            }
        };
        match &g.hex {
            Some(h) if *h == hex(&bytes) => match t.decode_json(&bytes) {
                Ok(back) if back == g.json => {}
                other => problems.push(format!("{key}: decoding is not the inverse of encoding: {other:?}")),
            },
            Some(h) => problems.push(format!(
                "{key}: the layout changed (golden {h}, now {}): bump its schema version",
                hex(&bytes)
            )),
            None if bless => {
                g.hex = Some(hex(&bytes));
                blessed = true;
            }
            None => problems.push(format!("{key}: no golden bytes yet; run with AMBIDEX_BLESS_WIRE=1")),
        }
    }
    (problems, blessed)
}

#[test]
fn every_wire_type_encodes_to_its_golden_bytes() {
    let mut golden = load();
    let registry = super::registry();
    let bless = std::env::var_os("AMBIDEX_BLESS_WIRE").is_some();
    let (mut problems, blessed) = check(registry, &mut golden, bless);
    for key in golden.keys() {
        if !registry.types().iter().any(|t| format!("{}@{}", t.name, t.schema_version) == *key) {
            problems.push(format!("{key}: a golden sample of a type this build does not register"));
        }
    }
    if blessed {
        let mut out = String::from("{\n");
        let n = golden.len();
        for (i, (k, g)) in golden.iter().enumerate() {
            let sep = if i + 1 < n { "," } else { "" };
            out.push_str(&format!("  {:?}: {}{sep}\n", k, serde_json::to_string(g).unwrap()));
        }
        out.push_str("}\n");
        std::fs::write(golden_path(), out).unwrap();
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn a_changed_layout_without_a_version_bump_fails() {
    // `ambidex.EchoGoal` with a field added (a serde default, so the old sample still parses).
    #[derive(Serialize, Deserialize)]
    struct EchoGoal {
        seq: u64,
        #[serde(default)]
        extra: u8,
    }
    impl crate::bus::Message for EchoGoal {
        const TYPE_NAME: &'static str = "ambidex.EchoGoal";
    }
    let mut golden = load();
    let mut changed = Registry::new();
    changed.add_type::<EchoGoal>();
    let (problems, _) = check(&changed, &mut golden, false);
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(problems[0].starts_with("ambidex.EchoGoal@1: the layout changed"), "{}", problems[0]);
    // The type as it is passes.
    let mut same = Registry::new();
    same.add_type::<super::diag::EchoGoal>();
    assert!(check(&same, &mut golden, false).0.is_empty());
}
