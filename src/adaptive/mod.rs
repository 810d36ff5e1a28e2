//! Adaptive (underactuated, compliant) hands: Yale OpenHand T42 variants, P3 and Model O.
//!
//! The pipeline of the seeds `adaptive-hand-primitives.txt` and `task-specific-models.txt`:
//! 1. [`hand_model`]: hand descriptions from `config/adaptive/*.yaml`.
//! 2. [`planar`]: the quasistatic equilibrium of a planar hand and a disc (constrained
//!    minimisation of the joint spring energy, solved by [`kkt`]), with contact forces,
//!    friction cones, rolling and a stability measure; [`spatial`]: the same for Model O and a
//!    sphere in 3-D; [`grasp`]: the grasp starts and Q_DC.
//! 3. [`explore`]: the workspace exploration; [`experiment`]: the rougher replay standing in for
//!    the real setup; [`store`]: the SQLite trials store and CSV import.
//! 4. [`primitives`]: features, k-means ([`kmeans`]) and PCA ([`pca`]) into synergy sets;
//!    [`plot`]: PNG pictures of them.
//! 5. [`task_model`]: random-forest task models (on a quadratic fit by [`least_squares`]), the
//!    classifier, and the similarity S.
//! 6. [`executor`]: primitive and move-object execution behind a `MotorBackend` trait.
//! 7. [`cli`]: `ambidex adaptive ...`.
//!
//! Frames: the hand frame has its origin at the palm centre, +y towards the fingertips, +x to
//! the right; units are metres, radians, newtons. Motor commands on the bus and in the synergy
//! files are normalised to [0, 1] of each motor's range, as the OpenHand driver commands them.
pub mod cli;
pub mod dynamixel;
pub mod executor;
pub mod experiment;
pub mod explore;
pub mod grasp;
pub mod hand_model;
pub mod kkt;
pub mod kmeans;
pub mod least_squares;
pub mod node;
pub mod pca;
pub mod planar;
pub mod plot;
pub mod primitives;
pub mod spatial;
pub mod store;
pub mod task_model;
