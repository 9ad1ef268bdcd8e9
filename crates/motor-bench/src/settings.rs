//! The tolerances, target counts and restart postures every IK row shares.

/// Position tolerance for every solver, metres.
pub const POSITION_TOLERANCE: f64 = 1e-4;
/// Orientation tolerance for every solver, radians (0.1°).
pub const ANGLE_TOLERANCE: f64 = 0.1 * std::f64::consts::PI / 180.0;
/// Targets per IK set.
pub const TARGETS: usize = 2000;
/// Rounds of the IK rows: each round times every row once, in turn, and a
/// row's fastest round counts, for every solver alike (the machine is
/// shared; slower rounds measure the neighbours, and interleaving the rounds
/// lets a busy spell slow every row, not only the one timed during it).
pub const REPEATS: usize = 3;
/// The tolerances `gestus realize` tracks with (`IkSettings::default`).
pub const PRODUCTION_POSITION_TOLERANCE: f64 = 1e-6;
pub const PRODUCTION_ANGLE_TOLERANCE: f64 = 1e-5;
/// The comfort step of one tracking frame at 60 fps, seconds (the default
/// frame rate of `gestus realize`; the comfort weight is 1 once a hold or
/// stroke has run for its onset).
pub const PRODUCTION_COMFORT_DT: f64 = 1.0 / 60.0;

/// The postures gestus's global solve restarts from (degrees, 7-DOF chain
/// order), so that `k` restarts from exactly the same ones.
pub use gestus_motor::ik::RESTART_POSTURES_DEG;
