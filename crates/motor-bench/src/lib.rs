//! Benchmarks of gestus-motor, printed as one table from one run:
//!
//! 1. inverse kinematics of the 7-DOF arm (shoulder to wrist), position plus
//!    orientation (the whole wrist frame), on the same targets for gestus
//!    and for the `k` crate's `JacobianIkSolver` built on the same chain:
//!    2000 targets near the current pose (as in tracking) and 2000 random
//!    reachable targets solved from the rest posture; rows pair like with
//!    like (one descent against one descent, restarts from the same
//!    postures against restarts), and gestus runs once more at the settings
//!    `gestus realize` tracks with (9-DOF arm, 1e-6 m / 1e-5 rad, the
//!    comfort step of a 60 fps frame) against `k` on the same 9-DOF chain
//!    and tolerances;
//! 2. whole-body throughput: agent-frames per second rendering a 10 s
//!    two-arm gesture sequence with hand shapes;
//! 3. the motor stage alone beside the whole chain a user runs (`realize`
//!    to a file) on one 30 s BML utterance ([`end_to_end`]).
//!
//! `k` is a dependency of this bench crate only, never of the engine.

pub mod end_to_end;
mod gestus_rows;
mod k_rows;
mod problems;
mod report;
mod settings;
mod throughput;

pub use gestus_rows::*;
pub use k_rows::*;
pub use problems::*;
pub use report::*;
pub use settings::*;
pub use throughput::*;
