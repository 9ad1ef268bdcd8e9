//! The IK rows of gestus: solving every target and summarising the errors.

use crate::problems::{timed, Problem};
use gestus_motor::{ArmBase, ArmGoal, ArmIk, ArmModel, ArmQ};

/// Outcome of one solver on one set.
pub struct IkRow {
    pub set: &'static str,
    /// How it was solved: "one descent", "restarts", "production".
    pub posture: &'static str,
    pub solver: String,
    pub micros_per_solve: f64,
    pub success: f64,
    pub mean_position_mm: f64,
    pub max_position_mm: f64,
    pub mean_angle_deg: f64,
    pub max_angle_deg: f64,
    pub limit_violations: usize,
    /// Mean iterations of the final descent (gestus only).
    pub iterations: Option<f64>,
}

/// Final errors measured with gestus's own forward kinematics for every
/// solver (checked against `Body::forward` by gestus-motor's tests).
pub(crate) fn errors<const N: usize>(
    arm: &ArmModel<N>,
    base: &ArmBase,
    q: &ArmQ<N>,
    p: &Problem<N>,
) -> (f64, f64) {
    let s = arm.forward(base, q);
    let pos = (s.wrist - p.position).norm();
    let ang = gestus_motor::arm::rotation_vector(&(p.rotation * s.rotation.transpose())).norm();
    (pos, ang)
}

/// What one row is: its set, how the solver starts, its tolerances.
#[derive(Clone, Copy)]
pub struct RowSpec {
    pub set: &'static str,
    pub posture: &'static str,
    pub position_tolerance: f64,
    pub angle_tolerance: f64,
}

pub(crate) fn summarise<const N: usize>(
    spec: RowSpec,
    solver: String,
    seconds: f64,
    solutions: &[ArmQ<N>],
    problems: &[Problem<N>],
    arm: &ArmModel<N>,
    base: &ArmBase,
) -> IkRow {
    let errs: Vec<(f64, f64)> = solutions
        .iter()
        .zip(problems)
        .map(|(q, p)| errors(arm, base, q, p))
        .collect();
    let ok: Vec<&(f64, f64)> = errs
        .iter()
        .filter(|r| {
            r.0 <= spec.position_tolerance * 1.000001 && r.1 <= spec.angle_tolerance * 1.000001
        })
        .collect();
    let n = ok.len().max(1) as f64;
    IkRow {
        set: spec.set,
        posture: spec.posture,
        solver,
        micros_per_solve: seconds * 1e6 / solutions.len() as f64,
        success: ok.len() as f64 / solutions.len() as f64,
        mean_position_mm: ok.iter().map(|r| r.0).sum::<f64>() / n * 1e3,
        max_position_mm: ok.iter().map(|r| r.0).fold(0.0, f64::max) * 1e3,
        mean_angle_deg: ok.iter().map(|r| r.1).sum::<f64>() / n * 180.0 / std::f64::consts::PI,
        max_angle_deg: ok.iter().map(|r| r.1).fold(0.0, f64::max) * 180.0 / std::f64::consts::PI,
        limit_violations: solutions.iter().filter(|q| !arm.within_limits(q)).count(),
        iterations: None,
    }
}

/// How gestus solves a set.
#[derive(Clone, Copy, PartialEq)]
pub enum GestusMode {
    /// One descent from the start posture, with a comfort step of this
    /// many seconds first (0: none).
    Single { comfort_dt: f64 },
    /// From the start, then from the restart postures if needed.
    Global,
}

pub fn run_gestus<const N: usize>(
    ik: &ArmIk<N>,
    base: &ArmBase,
    problems: &[Problem<N>],
    mode: GestusMode,
    name: &str,
    spec: RowSpec,
) -> IkRow {
    let ((solutions, iterations), seconds) = timed(|| {
        let mut solutions = Vec::with_capacity(problems.len());
        let mut iterations = 0usize;
        for p in problems {
            let mut q = p.start;
            let goal = ArmGoal::frame(p.position, p.rotation);
            let report = match mode {
                GestusMode::Single { comfort_dt } => ik.solve(base, &goal, &mut q, comfort_dt),
                GestusMode::Global => ik.solve_global(base, &goal, &mut q),
            };
            iterations += report.iterations;
            solutions.push(q);
        }
        (solutions, iterations)
    });
    let mut row = summarise(
        spec,
        name.to_string(),
        seconds,
        &solutions,
        problems,
        &ik.model,
        base,
    );
    row.iterations = Some(iterations as f64 / problems.len() as f64);
    row
}
