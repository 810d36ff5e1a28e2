//! Every shipped chart checks against the build's skills and the shipped catalogue, and the
//! build's catalogue knows every skill the bus serves, with the types of its wire types.

use std::path::Path;

use ambidex::hsm::skill_catalogue::{mismatches, FieldType};
use ambidex::hsm::{load, node};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn shipped_charts_check_against_the_catalogue() {
    let catalogue = node::catalogue_with(Some(&root().join("skills/catalogue.yaml")), true).unwrap();
    let mut charts = vec![
        root().join("statecharts/adaptive_primitives.yaml"),
        root().join("statecharts/jar_unscrew.yaml"),
    ];
    for e in std::fs::read_dir(root().join("statecharts/examples")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "yaml") {
            charts.push(p);
        }
    }
    assert!(charts.len() >= 4);
    for chart in charts {
        if let Err(e) = load::load_file(&chart, Some(&catalogue)) {
            panic!("{}: {e}", chart.display());
        }
    }
}

/// The build's catalogue comes from the wire types: every skill the bus serves is there with
/// a result type, and its example goal fits the goal type the catalogue derived.
#[test]
fn the_catalogue_covers_the_bus_skills() {
    let catalogue = node::build_catalogue();
    for skill in ambidex::wire::registry().skills() {
        let spec = catalogue
            .skills
            .get(skill.name)
            .unwrap_or_else(|| panic!("{} is not in the catalogue", skill.name));
        let example: serde_json::Value = serde_json::from_str(skill.goal_example).unwrap();
        let wrong = mismatches(&spec.goal, &example, "goal");
        assert!(wrong.is_empty(), "{}: {wrong:?}", skill.name);
        assert!(spec.result.is_some() && spec.feedback.is_some(), "{}", skill.name);
        assert!(spec.description.is_some(), "{}: no description", skill.name);
    }
    // The grasp result has what the hand server returns, and no `success` flag.
    let grasp = catalogue.skills["hand.grasp"].result.as_ref().unwrap();
    assert!(
        grasp.contains_key("touching") && grasp.contains_key("forces_n") && !grasp.contains_key("success")
    );
    let ukr = &catalogue.skills["hand.ukr_cycle"].goal;
    assert_eq!(ukr["cycles"].ty, FieldType::Integer);
    assert!(!ukr["squeeze_m"].required);
}
