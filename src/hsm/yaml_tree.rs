//! A YAML document as a tree whose every node keeps its line and column.
//!
//! Built from `yaml-rust2`'s marked parser events: serde_yaml 0.9 drops the positions of values,
//! and a checker that names `file:line:col` for every problem needs them for every node.

use super::diagnostic::Pos;
use std::collections::HashMap;
use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
use yaml_rust2::scanner::{Marker, TScalarStyle};

#[derive(Debug, Clone, PartialEq)]
pub enum YKind {
    /// A scalar; `plain` is false for quoted or block scalars (always strings).
    Scalar {
        text: String,
        plain: bool,
    },
    Seq(Vec<YNode>),
    /// Keys and values in document order (duplicates kept, for the checker to report).
    Map(Vec<(YNode, YNode)>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct YNode {
    pub kind: YKind,
    pub pos: Pos,
}

impl YNode {
    pub fn as_str(&self) -> Option<&str> {
        match &self.kind {
            YKind::Scalar { text, .. } => Some(text),
            _ => None,
        }
    }
    pub fn is_null(&self) -> bool {
        matches!(&self.kind, YKind::Scalar { text, plain: true } if text.is_empty() || text == "~" || text == "null")
    }
    pub fn as_map(&self) -> Option<&[(YNode, YNode)]> {
        match &self.kind {
            YKind::Map(m) => Some(m),
            _ => None,
        }
    }
    pub fn as_seq(&self) -> Option<&[YNode]> {
        match &self.kind {
            YKind::Seq(s) => Some(s),
            _ => None,
        }
    }
    pub fn get(&self, key: &str) -> Option<&YNode> {
        self.as_map()?.iter().find(|(k, _)| k.as_str() == Some(key)).map(|(_, v)| v)
    }
    pub fn kind_name(&self) -> &'static str {
        match &self.kind {
            YKind::Scalar { .. } if self.is_null() => "nothing",
            YKind::Scalar { .. } => "a scalar",
            YKind::Seq(_) => "a list",
            YKind::Map(_) => "a mapping",
        }
    }
    /// The node as JSON: plain scalars become null/bool/number where they read as one.
    pub fn to_json(&self) -> serde_json::Value {
        match &self.kind {
            YKind::Scalar { text, plain } => {
                if !plain {
                    return serde_json::Value::String(text.clone());
                }
                plain_scalar_json(text)
            }
            YKind::Seq(s) => serde_json::Value::Array(s.iter().map(|n| n.to_json()).collect()),
            YKind::Map(m) => serde_json::Value::Object(
                m.iter().map(|(k, v)| (k.as_str().unwrap_or_default().to_string(), v.to_json())).collect(),
            ),
        }
    }
}

/// YAML 1.2 core schema reading of a plain scalar.
pub fn plain_scalar_json(text: &str) -> serde_json::Value {
    match text {
        "" | "~" | "null" | "Null" | "NULL" => return serde_json::Value::Null,
        "true" | "True" | "TRUE" => return serde_json::Value::Bool(true),
        "false" | "False" | "FALSE" => return serde_json::Value::Bool(false),
        _ => {}
    }
    if let Ok(i) = text.parse::<i64>() {
        return serde_json::Value::from(i);
    }
    if text.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '+' || c == '.') {
        if let Ok(f) = text.parse::<f64>() {
            if f.is_finite() {
                return serde_json::Value::from(f);
            }
        }
    }
    serde_json::Value::String(text.to_string())
}

/// A YAML syntax error with its position.
#[derive(Debug, Clone, PartialEq)]
pub struct YamlSyntaxError {
    pub pos: Pos,
    pub message: String,
}

/// Deeper documents are rejected, so that the recursive loader cannot exhaust the stack.
pub const MAX_DEPTH: usize = 128;

enum Frame {
    Seq(Pos, usize, Vec<YNode>),
    Map(Pos, usize, Vec<(YNode, YNode)>, Option<YNode>),
}

#[derive(Default)]
struct Builder {
    stack: Vec<Frame>,
    root: Option<YNode>,
    anchors: HashMap<usize, YNode>,
    docs: usize,
    error: Option<YamlSyntaxError>,
}

fn pos_of(m: &Marker) -> Pos {
    // yaml-rust2 lines are 1-based and columns 0-based.
    Pos::new(m.line() as u32, m.col() as u32 + 1)
}

impl Builder {
    fn finish(&mut self, node: YNode, anchor: usize) {
        if anchor > 0 {
            self.anchors.insert(anchor, node.clone());
        }
        match self.stack.last_mut() {
            None => {
                if self.root.is_none() {
                    self.root = Some(node);
                }
            }
            Some(Frame::Seq(_, _, items)) => items.push(node),
            Some(Frame::Map(_, _, entries, key)) => match key.take() {
                None => *key = Some(node),
                Some(k) => entries.push((k, node)),
            },
        }
    }
}

impl MarkedEventReceiver for Builder {
    fn on_event(&mut self, ev: Event, mark: Marker) {
        if self.error.is_some() {
            return;
        }
        let pos = pos_of(&mark);
        match ev {
            Event::DocumentStart => {
                self.docs += 1;
                if self.docs > 1 {
                    self.error = Some(YamlSyntaxError {
                        pos,
                        message: "a chart file holds one YAML document; found a second".into(),
                    });
                }
            }
            Event::Scalar(text, style, anchor, _) => {
                let plain = style == TScalarStyle::Plain;
                self.finish(YNode { kind: YKind::Scalar { text, plain }, pos }, anchor);
            }
            Event::Alias(id) => match self.anchors.get(&id).cloned() {
                Some(mut n) => {
                    n.pos = pos;
                    self.finish(n, 0);
                }
                None => {
                    self.error = Some(YamlSyntaxError { pos, message: "alias to an unknown anchor".into() })
                }
            },
            Event::SequenceStart(..) | Event::MappingStart(..) if self.stack.len() >= MAX_DEPTH => {
                self.error =
                    Some(YamlSyntaxError { pos, message: format!("nesting deeper than {MAX_DEPTH} levels") });
            }
            Event::SequenceStart(anchor, _) => self.stack.push(Frame::Seq(pos, anchor, Vec::new())),
            Event::MappingStart(anchor, _) => self.stack.push(Frame::Map(pos, anchor, Vec::new(), None)),
            Event::SequenceEnd | Event::MappingEnd => match self.stack.pop() {
                Some(Frame::Seq(p, a, items)) => self.finish(YNode { kind: YKind::Seq(items), pos: p }, a),
                Some(Frame::Map(p, a, entries, _)) => {
                    // A block mapping's start mark lies past its first key; use the key's.
                    let p = entries.first().map_or(p, |(k, _)| p.min(k.pos));
                    self.finish(YNode { kind: YKind::Map(entries), pos: p }, a)
                }
                None => {}
            },
            _ => {}
        }
    }
}

/// Parses one YAML document into a positioned tree. An empty document is a null scalar.
pub fn parse_yaml(text: &str) -> Result<YNode, YamlSyntaxError> {
    let mut b = Builder::default();
    let mut parser = Parser::new_from_str(text);
    if let Err(e) = parser.load(&mut b, true) {
        let m = e.marker();
        return Err(YamlSyntaxError { pos: pos_of(m), message: e.info().to_string() });
    }
    if let Some(e) = b.error {
        return Err(e);
    }
    Ok(b.root
        .unwrap_or(YNode { kind: YKind::Scalar { text: String::new(), plain: true }, pos: Pos::new(1, 1) }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_positions_of_values() {
        let n = parse_yaml("a:\n  b: [1, \"x\"]\n  c: hello\n").unwrap();
        let a = n.get("a").unwrap();
        assert_eq!(a.pos, Pos::new(2, 3));
        let b = a.get("b").unwrap();
        assert_eq!(b.pos, Pos::new(2, 6));
        let items = b.as_seq().unwrap();
        assert_eq!(items[1].pos, Pos::new(2, 10));
        assert_eq!(a.get("c").unwrap().pos, Pos::new(3, 6));
        assert_eq!(b.to_json(), serde_json::json!([1, "x"]));
    }

    #[test]
    fn quoted_scalars_stay_strings() {
        let n = parse_yaml("a: \"1\"\nb: 1\nc: true\nd: 0.5\n").unwrap();
        assert_eq!(n.to_json(), serde_json::json!({"a": "1", "b": 1, "c": true, "d": 0.5}));
    }

    #[test]
    fn syntax_error_has_position() {
        let e = parse_yaml("a: [1, 2\nb: 3\n").unwrap_err();
        assert!(e.pos.line >= 1, "{e:?}");
        assert!(!e.message.is_empty());
    }
}
