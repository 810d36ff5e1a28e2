//! Key expressions of ambidex: `ambidex/<cell>/<node>/<topic>`.
//!
//! A node name has one or more chunks (`speech`, `arm/right`); a topic has one or more chunks
//! (`state`, `objects/jar`). Chunks that start with `_` are reserved for the framework:
//!
//! | key | what |
//! | --- | --- |
//! | `ambidex/<cell>/<node>/_alive` | liveliness token of a live node |
//! | `ambidex/<cell>/<node>/_skill/<skill>` | queryable serving a skill, and its liveliness token |
//! | `ambidex/<cell>/<node>/_topic/<topic>` | liveliness token announcing a published topic |
//! | `ambidex/<cell>/<node>/_cancel` | queryable that cancels a running goal of the node |
//! | `ambidex/<cell>/<node>/_raw_echo` | bare queryable echoing its payload (bench baseline) |
//! | `ambidex/<cell>/_caller/<session>` | liveliness token of a session that has called a skill |
//! | `ambidex/<cell>/events/<source>/<name>` | events for the statechart |
//! | `ambidex/<cell>/_clock/time`, `_clock/wait` | the simulated world's clock and its followers' waits ([`super::clock`]) |

use thiserror::Error;

/// A name that cannot be used in a key expression.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("invalid {what} name `{name}`: {why}")]
pub struct NameError {
    pub what: &'static str,
    pub name: String,
    pub why: &'static str,
}

fn check_chunks(what: &'static str, name: &str, allow_dot: bool) -> Result<(), NameError> {
    let err = |why| Err(NameError { what, name: name.to_string(), why });
    if name.is_empty() {
        return err("it is empty");
    }
    for chunk in name.split('/') {
        if chunk.is_empty() {
            return err("it has an empty chunk (leading, trailing or double '/')");
        }
        if chunk.starts_with('_') {
            return err("chunks starting with '_' are reserved for the framework");
        }
        let ok = chunk.chars().all(|c| {
            c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_' || (allow_dot && c == '.')
        });
        if !ok {
            return err(
                "use lowercase ASCII letters, digits, '-' and '_' (and '.' in skill and topic names)",
            );
        }
    }
    Ok(())
}

/// Checks a cell name: one chunk.
pub fn check_cell(name: &str) -> Result<(), NameError> {
    check_chunks("cell", name, false)?;
    if name.contains('/') {
        return Err(NameError {
            what: "cell",
            name: name.into(),
            why: "a cell name is one chunk, without '/'",
        });
    }
    Ok(())
}

/// Checks a node name such as `speech` or `arm/right`.
pub fn check_node(name: &str) -> Result<(), NameError> {
    check_chunks("node", name, false)
}

/// Checks a skill name such as `speech.say`: one chunk, dots allowed.
pub fn check_skill(name: &str) -> Result<(), NameError> {
    check_chunks("skill", name, true)?;
    if name.contains('/') {
        return Err(NameError {
            what: "skill",
            name: name.into(),
            why: "a skill name is one chunk; use '.' to group",
        });
    }
    Ok(())
}

/// Checks a topic name such as `state` or `objects/jar`.
pub fn check_topic(name: &str) -> Result<(), NameError> {
    check_chunks("topic", name, true)
}

pub fn node_prefix(cell: &str, node: &str) -> String {
    format!("ambidex/{cell}/{node}")
}
pub fn topic(cell: &str, node: &str, topic: &str) -> String {
    format!("ambidex/{cell}/{node}/{topic}")
}
pub fn alive(cell: &str, node: &str) -> String {
    format!("ambidex/{cell}/{node}/_alive")
}
pub fn skill(cell: &str, node: &str, skill: &str) -> String {
    format!("ambidex/{cell}/{node}/_skill/{skill}")
}
/// The selector a client queries: any node of the cell serving `skill`.
pub fn skill_any_node(cell: &str, skill: &str) -> String {
    format!("ambidex/{cell}/**/_skill/{skill}")
}
pub fn topic_token(cell: &str, node: &str, topic: &str) -> String {
    format!("ambidex/{cell}/{node}/_topic/{topic}")
}
pub fn cancel(cell: &str, node: &str) -> String {
    format!("ambidex/{cell}/{node}/_cancel")
}
/// The cancel queryables of every node of the cell.
pub fn cancel_any_node(cell: &str) -> String {
    format!("ambidex/{cell}/**/_cancel")
}
/// A bare Zenoh queryable that returns its payload: the baseline of `ambidex bus bench`.
pub fn raw_echo(cell: &str, node: &str) -> String {
    format!("ambidex/{cell}/{node}/_raw_echo")
}
/// The liveliness token of a session that calls skills (`id`: its Zenoh session id): a
/// skill's server sees the caller vanish when the token goes.
pub fn caller(cell: &str, id: &str) -> String {
    format!("ambidex/{cell}/_caller/{id}")
}
pub fn event(cell: &str, source: &str, name: &str) -> String {
    format!("ambidex/{cell}/events/{source}/{name}")
}
/// Every liveliness token of the cell.
pub fn all_tokens(cell: &str) -> String {
    format!("ambidex/{cell}/**")
}
/// Every node-alive token of the cell.
pub fn all_alive(cell: &str) -> String {
    format!("ambidex/{cell}/**/_alive")
}

/// What a framework key says about a node.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TokenKind {
    Alive,
    Skill(String),
    Topic(String),
}

/// Splits a framework key into (cell, node, kind). Returns `None` for data keys.
pub fn parse_token(key: &str) -> Option<(String, String, TokenKind)> {
    let rest = key.strip_prefix("ambidex/")?;
    let (cell, rest) = rest.split_once('/')?;
    let chunks: Vec<&str> = rest.split('/').collect();
    let marker = chunks.iter().position(|c| c.starts_with('_'))?;
    if marker == 0 {
        return None;
    }
    let node = chunks[..marker].join("/");
    let tail = chunks[marker + 1..].join("/");
    let kind = match chunks[marker] {
        "_alive" if tail.is_empty() => TokenKind::Alive,
        "_skill" if !tail.is_empty() => TokenKind::Skill(tail),
        "_topic" if !tail.is_empty() => TokenKind::Topic(tail),
        _ => return None,
    };
    Some((cell.to_string(), node, kind))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        assert!(check_node("arm/right").is_ok());
        assert!(check_node("Arm").is_err());
        assert!(check_node("arm//right").is_err());
        assert!(check_node("_x").is_err());
        assert!(check_node("a*").is_err());
        assert!(check_skill("speech.say").is_ok());
        assert!(check_skill("speech/say").is_err());
        assert!(check_cell("lab").is_ok());
        assert!(check_cell("lab/2").is_err());
    }

    #[test]
    fn tokens_round_trip() {
        assert_eq!(
            parse_token(&alive("lab", "arm/right")),
            Some(("lab".into(), "arm/right".into(), TokenKind::Alive))
        );
        assert_eq!(
            parse_token(&skill("lab", "speech", "speech.say")),
            Some(("lab".into(), "speech".into(), TokenKind::Skill("speech.say".into())))
        );
        assert_eq!(
            parse_token(&topic_token("lab", "vision", "objects/jar")),
            Some(("lab".into(), "vision".into(), TokenKind::Topic("objects/jar".into())))
        );
        assert_eq!(parse_token("ambidex/lab/arm/right/state"), None);
        assert_eq!(parse_token("other/lab/x/_alive"), None);
        assert_eq!(parse_token(&caller("lab", "a1b2")), None);
    }
}
