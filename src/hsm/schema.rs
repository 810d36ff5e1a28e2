//! JSON Schema (draft 2020-12) of the YAML chart format, for editors (`ambidex chart schema`).
//! The schema text lives in `statechart.schema.json` next to this file.

/// The schema as text (pretty JSON).
pub const CHART_SCHEMA: &str = include_str!("statechart.schema.json");

pub fn chart_schema() -> serde_json::Value {
    // The file is part of the build and parsed in a test, so this cannot fail at run time.
    serde_json::from_str(CHART_SCHEMA).unwrap_or(serde_json::Value::Null)
}

#[cfg(test)]
mod tests {
    #[test]
    fn schema_is_json_with_the_state_definition() {
        let s: serde_json::Value = serde_json::from_str(super::CHART_SCHEMA).unwrap();
        assert!(s["$defs"]["state"].is_object());
        assert_eq!(s["required"], serde_json::json!(["states"]));
    }
}
