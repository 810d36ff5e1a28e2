//! Every shipped chart checks against the shipped skill catalogue, and the catalogue knows
//! every skill the bus serves with the goal fields the bus expects.

use std::path::Path;

use ambidex::hsm::load;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn shipped_charts_check_against_the_catalogue() {
    let catalogue = load::load_catalogue(&root().join("skills/catalogue.yaml")).unwrap();
    let mut charts = vec![root().join("statecharts/adaptive_primitives.yaml")];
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

#[test]
fn the_catalogue_covers_the_bus_skills() {
    let catalogue = load::load_catalogue(&root().join("skills/catalogue.yaml")).unwrap();
    for skill in ambidex::wire::registry().skills() {
        let spec = catalogue
            .skills
            .get(skill.name)
            .unwrap_or_else(|| panic!("{} is not in the catalogue", skill.name));
        let example: serde_json::Value = serde_json::from_str(skill.goal_example).unwrap();
        for (field, value) in example.as_object().unwrap() {
            let f =
                spec.goal.get(field).unwrap_or_else(|| panic!("{}: catalogue lacks `{field}`", skill.name));
            assert!(
                f.ty.accepts(value),
                "{}.{field}: catalogue says {}, example has {value}",
                skill.name,
                f.ty.name()
            );
        }
        for (field, f) in &spec.goal {
            if f.required {
                assert!(
                    example.get(field).is_some(),
                    "{}: required `{field}` missing from the example",
                    skill.name
                );
            }
        }
    }
}
