//! The node kinds of this build: the one list a new kind is registered in.
//!
//! [`node_kinds!`] turns the list into the settings of any kind ([`AnySettings`], read from a
//! cell file), the `ambidex node KIND` subcommands with each kind's own flags
//! ([`NodeCommand`]), and the dispatch that loads and starts a node of any kind.

use super::NodeHandle;
use crate::bus::Bus;
use crate::node_kind::{NodeEnv, NodeKind};

macro_rules! node_kinds {
    ($( $(#[cfg($c:meta)])? $variant:ident => $ty:ty ),* $(,)?) => {
        /// The settings of a node of any kind.
        #[derive(Debug, Clone)]
        pub enum AnySettings {
            $( $(#[cfg($c)])? $variant(<$ty as NodeKind>::Settings), )*
        }

        /// `ambidex node KIND`: one subcommand per kind, with that kind's flags.
        #[derive(clap::Subcommand, Debug, Clone)]
        pub enum NodeCommand {
            $( $(#[cfg($c)])? #[command(about = <$ty as NodeKind>::ABOUT)] $variant(<$ty as NodeKind>::Args), )*
        }

        /// The names of the node kinds of this build.
        pub const KINDS: &[&str] = &[ $( $(#[cfg($c)])? <$ty as NodeKind>::KIND, )* ];

        impl AnySettings {
            /// The kind these settings are for.
            pub fn kind(&self) -> &'static str {
                match self { $( $(#[cfg($c)])? AnySettings::$variant(_) => <$ty as NodeKind>::KIND, )* }
            }

            /// The default settings of `kind`, if this build has that kind.
            pub fn default_for(kind: &str) -> Option<AnySettings> {
                $( $(#[cfg($c)])? if kind == <$ty as NodeKind>::KIND {
                    return Some(AnySettings::$variant(Default::default()));
                } )*
                None
            }

            /// The node's name on the bus when none is given.
            pub fn default_name(&self) -> String {
                match self { $( $(#[cfg($c)])? AnySettings::$variant(s) => <$ty as NodeKind>::default_name(s), )* }
            }

            /// Reads the settings of `kind` (which must be one of [`KINDS`]).
            pub(super) fn deserialize_for<'de, D: serde::Deserializer<'de>>(
                kind: &str,
                d: D,
            ) -> Result<AnySettings, D::Error> {
                $( $(#[cfg($c)])? if kind == <$ty as NodeKind>::KIND {
                    return <<$ty as NodeKind>::Settings as serde::Deserialize>::deserialize(d)
                        .map(AnySettings::$variant);
                } )*
                Err(serde::de::Error::custom(format!("unknown node kind `{kind}`")))
            }
        }

        impl NodeCommand {
            /// The kind this subcommand runs.
            pub fn kind(&self) -> &'static str {
                match self { $( $(#[cfg($c)])? NodeCommand::$variant(_) => <$ty as NodeKind>::KIND, )* }
            }

            /// `base` (the cell file's settings of this kind, or the defaults) with the flags
            /// that were given applied.
            pub fn apply(self, base: Option<AnySettings>) -> AnySettings {
                match self {
                    $( $(#[cfg($c)])? NodeCommand::$variant(args) => {
                        let mut s = match base {
                            Some(AnySettings::$variant(s)) => s,
                            _ => Default::default(),
                        };
                        <$ty as NodeKind>::apply_args(args, &mut s);
                        AnySettings::$variant(s)
                    } )*
                }
            }
        }

        /// Loads a node of any kind (before it joins), then starts it on `bus` as `name`.
        pub(super) async fn load_and_start(
            bus: &Bus,
            name: &str,
            settings: &AnySettings,
            env: &NodeEnv,
        ) -> anyhow::Result<NodeHandle> {
            match settings {
                $( $(#[cfg($c)])? AnySettings::$variant(s) => super::start_kind::<$ty>(bus, name, s, env).await, )*
            }
        }
    };
}

node_kinds! {
    Speech => crate::speech::node::SpeechNode,
    Diag => crate::diag::DiagNode,
    Hsm => crate::hsm::node::HsmNode,
    #[cfg(feature = "vision")]
    Vision => crate::vision::VisionNode,
    Sim => crate::sim::bus_adapter::SimNode,
    Adaptive => crate::adaptive::node::AdaptiveNode,
    Hand => crate::hand::node::HandNode,
    Arm => crate::arm::node::ArmNode,
}
