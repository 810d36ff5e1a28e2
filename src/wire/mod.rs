//! The wire types: every message, skill goal, feedback and result that ambidex puts on the bus,
//! one file per node family, and the typed topic constructors ([`topics`]).
//!
//! This layer sits between the bus (which knows no domain type) and the cores (which know no
//! bus). It imports only the bus and serde. A core's own types convert to and from these with
//! `From` at the node's edge, so refactoring a core type cannot change the wire by accident:
//! `golden.json` beside this file holds the encoded bytes of every type at its schema version,
//! and a test checks them.
//!
//! Types are declared with [`wire_messages!`] and skills with [`wire_skill!`], so a wire name is
//! always `<family>.<RustName>` (`hand.GraspGoal`) and cannot drift from the Rust name.
//! [`registry()`] lists them all for the tools that decode by name (`ambidex bus echo`, `bus
//! call`, the statechart's skill runner).

use std::sync::OnceLock;

use crate::bus::registry::Registry;

/// Declares wire messages of one family: each struct or enum gets `impl Message` with the
/// wire name `<family>.<Name>` and a schema version (default 1; after the attributes,
/// `[schema_version = 2]` sets another), and a JSON schema (`schemars`, from its doc comments
/// and serde attributes) that the skill catalogue and the tools read.
///
/// ```ignore
/// wire_messages! { family "hand";
///     /// `hand.grasp` goal.
///     #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
///     pub struct GraspGoal { pub prototype: String }
/// }
/// ```
#[macro_export]
macro_rules! wire_messages {
    (family $family:literal; $( $(#[$m:meta])* $([schema_version = $v:literal])? pub $what:ident $name:ident $body:tt $(;)? )*) => {
        $(
            $(#[$m])*
            #[derive(schemars::JsonSchema)]
            pub $what $name $body
            impl $crate::bus::Message for $name {
                const TYPE_NAME: &'static str = concat!($family, ".", stringify!($name));
                $(const SCHEMA_VERSION: u16 = $v;)?
            }
        )*
    };
}

/// Declares a skill: a unit struct named after it with `impl Skill`. Its doc comment is the
/// skill's description in the catalogue (`ambidex chart skills`).
///
/// ```ignore
/// wire_skill!(/// `hand.grasp`: close a prototype.
///     Grasp = "hand.grasp", GraspGoal, GraspFeedback, GraspResult);
/// ```
#[macro_export]
macro_rules! wire_skill {
    ($(#[$m:meta])* $name:ident = $skill:literal, $goal:ty, $feedback:ty, $result:ty) => {
        $(#[$m])*
        #[derive(Debug, Clone, Copy, schemars::JsonSchema)]
        pub struct $name;
        impl $crate::bus::Skill for $name {
            const NAME: &'static str = $skill;
            type Goal = $goal;
            type Feedback = $feedback;
            type Result = $result;
        }
    };
}

pub mod adaptive;
pub mod arm;
pub mod common;
pub mod diag;
#[cfg(test)]
mod golden;
pub mod hand;
pub mod hsm;
pub mod sim;
pub mod speech;
pub mod topics;
pub mod vision;

pub use common::{GrayFrame, JointState};

/// Every wire type and skill of this build. The first call also installs it as the bus's
/// registry, so that decoding errors name the type a payload holds.
pub fn registry() -> &'static Registry {
    static REGISTRY: OnceLock<&'static Registry> = OnceLock::new();
    REGISTRY.get_or_init(|| {
        let mut r = Registry::with_bus_types();
        common::register(&mut r);
        diag::register(&mut r);
        speech::register(&mut r);
        hand::register(&mut r);
        adaptive::register(&mut r);
        arm::register(&mut r);
        sim::register(&mut r);
        vision::register(&mut r);
        hsm::register(&mut r);
        let r: &'static Registry = Box::leak(Box::new(r));
        crate::bus::registry::install(r);
        r
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bus::codec;

    #[test]
    fn tags_are_unique_and_examples_parse() {
        let r = registry();
        let mut seen = std::collections::HashSet::new();
        for t in r.types() {
            assert!(seen.insert(t.tag), "tag collision for {}", t.name);
        }
        for s in r.skills() {
            let v: serde_json::Value = serde_json::from_str(s.goal_example).unwrap();
            s.encode_goal(v).unwrap_or_else(|e| panic!("{}: {e}", s.name));
            assert!(r.type_named(s.goal_type).is_some(), "{}: goal type not registered", s.name);
            assert!(r.type_named(s.feedback_type).is_some(), "{}: feedback type not registered", s.name);
            assert!(r.type_named(s.result_type).is_some(), "{}: result type not registered", s.name);
        }
    }

    #[test]
    fn json_of_any_known_payload() {
        let bytes = codec::encode(&diag::EchoGoal { seq: 4 });
        let (name, v) = registry().to_json(&bytes).unwrap();
        assert_eq!(name, "ambidex.EchoGoal");
        assert_eq!(v["seq"], 4);
    }

    #[test]
    fn wrong_type_is_named_once_installed() {
        registry();
        let bytes = codec::encode(&diag::EchoGoal { seq: 4 });
        let err = codec::decode::<hand::GraspGoal>(&bytes).unwrap_err().to_string();
        assert!(
            err.contains("expected a `hand.GraspGoal` message but the payload holds `ambidex.EchoGoal`"),
            "{err}"
        );
    }
}
