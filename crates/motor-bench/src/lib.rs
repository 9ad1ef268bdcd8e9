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

use std::time::Instant;

use gestus_body::{Body, Side as BodySide};
use gestus_motor::{Arm7, Arm9, ArmBase, ArmGoal, ArmIk, ArmModel, ArmQ, ForceLaw};
use gestus_plan::{
    ConstraintKind, CurveShape, HeadMovementKind, Limbs, Movement, MovementPlan, PlannedGesture,
    PlannedHeadMovement, Side, Symmetry, SyncPoints, TimeWindow, TimedConstraint,
};
use k::nalgebra as kna;
use nalgebra::{Matrix3, Vector3};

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

/// The postures gestus's global solve restarts from (`SEEDS` in
/// gestus-motor's `ik/global.rs`, degrees, 7-DOF chain order), copied so that
/// `k` restarts from exactly the same ones.
pub const RESTART_POSTURES_DEG: [[f64; 7]; 8] = [
    [90.0, 10.0, 0.0, 90.0, 0.0, 0.0, 0.0],
    [150.0, 20.0, 0.0, 30.0, 0.0, 0.0, 0.0],
    [20.0, 90.0, 0.0, 60.0, 0.0, 0.0, 0.0],
    [60.0, 60.0, -60.0, 100.0, 0.0, 0.0, 0.0],
    [60.0, 30.0, 60.0, 100.0, 0.0, 0.0, 0.0],
    [120.0, 120.0, 0.0, 90.0, 0.0, 0.0, 0.0],
    [0.0, 10.0, 0.0, 130.0, 0.0, 0.0, 0.0],
    [-30.0, 20.0, 0.0, 60.0, 0.0, 0.0, 0.0],
];

/// One timed pass of `f`: its result and the seconds it took.
pub fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t0 = Instant::now();
    let r = f();
    (r, t0.elapsed().as_secs_f64())
}

/// Deterministic pseudo-random numbers in [0, 1).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// One IK problem: a start posture and a reachable wrist frame.
#[derive(Clone, Copy)]
pub struct Problem<const N: usize> {
    pub start: ArmQ<N>,
    pub position: Vector3<f64>,
    pub rotation: Matrix3<f64>,
}

fn random_q<const N: usize>(ik: &ArmIk<N>, rng: &mut Lcg) -> ArmQ<N> {
    let arm = &ik.model;
    let mut q =
        ArmQ::<N>::from_fn(|k, _| arm.lower[k] + rng.next_f64() * (arm.upper[k] - arm.lower[k]));
    ik.constrain(&mut q);
    q
}

/// Targets near the current pose: from a random posture, the frame after
/// every DOF moved by up to ±0.05 rad (a wrist step of a few centimetres,
/// several frames of a fast stroke at 60 fps). Postures obey `ik`'s
/// constraints (limits, and the shoulder rhythm where it has one).
pub fn near_problems<const N: usize>(ik: &ArmIk<N>, base: &ArmBase, n: usize) -> Vec<Problem<N>> {
    let mut rng = Lcg(0x5eed_0001);
    (0..n)
        .map(|_| {
            let start = random_q(ik, &mut rng);
            let mut goal = start;
            for k in 0..N {
                goal[k] += (rng.next_f64() - 0.5) * 0.1;
            }
            ik.constrain(&mut goal);
            let s = ik.model.forward(base, &goal);
            Problem {
                start,
                position: s.wrist,
                rotation: s.rotation,
            }
        })
        .collect()
}

/// Random reachable targets (the frame of a random posture within the
/// limits), solved from the rest posture.
pub fn far_problems<const N: usize>(ik: &ArmIk<N>, base: &ArmBase, n: usize) -> Vec<Problem<N>> {
    let mut rng = Lcg(0x5eed_0002);
    (0..n)
        .map(|_| {
            let s = ik.model.forward(base, &random_q(ik, &mut rng));
            Problem {
                start: ik.model.rest_q(),
                position: s.wrist,
                rotation: s.rotation,
            }
        })
        .collect()
}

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
fn errors<const N: usize>(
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

fn summarise<const N: usize>(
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

fn k_rotation(r: &Matrix3<f64>) -> kna::UnitQuaternion<f64> {
    let rot = kna::Rotation3::from_matrix_unchecked(kna::Matrix3::new(
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        r[(1, 0)],
        r[(1, 1)],
        r[(1, 2)],
        r[(2, 0)],
        r[(2, 1)],
        r[(2, 2)],
    ));
    kna::UnitQuaternion::from_rotation_matrix(&rot)
}

/// The same chain in `k`: a fixed root at the arm's base, then one
/// rotational node per DOF with the joint offsets and axes of gestus's arm
/// model and its limits.
pub fn k_chain<const N: usize>(arm: &ArmModel<N>, base: &ArmBase) -> k::SerialChain<f64> {
    let root: k::Node<f64> = k::NodeBuilder::new()
        .name("base")
        .translation(kna::Translation3::new(
            base.position.x,
            base.position.y,
            base.position.z,
        ))
        .rotation(k_rotation(&base.rotation))
        .into_node();
    let mut nodes = vec![root];
    for i in 0..N {
        let a = arm.axis(i);
        let o = arm.offset(i);
        let node: k::Node<f64> = k::NodeBuilder::new()
            .name(&format!("dof{i}"))
            .translation(kna::Translation3::new(o.x, o.y, o.z))
            .joint_type(k::JointType::Rotational {
                axis: kna::Unit::new_normalize(kna::Vector3::new(a.x, a.y, a.z)),
            })
            .limits(Some(k::joint::Range::new(arm.lower[i], arm.upper[i])))
            .into_node();
        node.set_parent(nodes.last().expect("the root is there"));
        nodes.push(node);
    }
    k::SerialChain::from_end(nodes.last().expect("N nodes"))
}

fn k_target<const N: usize>(p: &Problem<N>) -> kna::Isometry3<f64> {
    kna::Isometry3::from_parts(
        kna::Translation3::new(p.position.x, p.position.y, p.position.z),
        k_rotation(&p.rotation),
    )
}

/// Weighted task error of a posture (position; orientation × 0.1 m/rad,
/// gestus's `orientation_length`), which ranks restart postures.
fn weighted_error<const N: usize>(
    arm: &ArmModel<N>,
    base: &ArmBase,
    q: &ArmQ<N>,
    p: &Problem<N>,
) -> f64 {
    let (pos, ang) = errors(arm, base, q, p);
    (pos * pos + (0.1 * ang) * (0.1 * ang)).sqrt()
}

/// The start posture and then gestus's restart postures, nearest to the
/// goal first (the ranking of gestus's global solve), for `k`.
fn k_starts<const N: usize>(arm: &ArmModel<N>, base: &ArmBase, p: &Problem<N>) -> Vec<ArmQ<N>> {
    let offset = N - 7;
    let mut restarts: Vec<(f64, ArmQ<N>)> = RESTART_POSTURES_DEG
        .iter()
        .map(|deg| {
            let mut c = p.start;
            for (k, d) in deg.iter().enumerate() {
                c[offset + k] = d.to_radians();
            }
            arm.clamp(&mut c);
            (weighted_error(arm, base, &c, p), c)
        })
        .collect();
    restarts.sort_by(|a, b| a.0.total_cmp(&b.0));
    std::iter::once(p.start)
        .chain(restarts.into_iter().map(|r| r.1))
        .collect()
}

/// `k`'s solver on a set: one descent from the start, or (`restarts`)
/// also from gestus's restart postures until one reaches the goal.
pub fn run_k<const N: usize>(
    arm: &ArmModel<N>,
    base: &ArmBase,
    problems: &[Problem<N>],
    multiplier: f64,
    tries: usize,
    restarts: bool,
    spec: RowSpec,
) -> IkRow {
    use k::InverseKinematicsSolver;
    let chain = k_chain(arm, base);
    let solver = k::JacobianIkSolver::new(
        spec.position_tolerance,
        spec.angle_tolerance,
        multiplier,
        tries,
    );
    let targets: Vec<kna::Isometry3<f64>> = problems.iter().map(k_target).collect();
    let (solutions, seconds) = timed(|| {
        let mut solutions = Vec::with_capacity(problems.len());
        for (p, target) in problems.iter().zip(&targets) {
            let starts = if restarts {
                k_starts(arm, base, p)
            } else {
                vec![p.start]
            };
            let mut best: Option<(f64, ArmQ<N>)> = None;
            for start in starts {
                // Every start is inside the limits, so this cannot fail.
                let _ = chain.set_joint_positions(start.as_slice());
                // A failed solve leaves k's chain at its start posture.
                let reached = solver.solve(&chain, target).is_ok();
                let q = ArmQ::<N>::from_column_slice(&chain.joint_positions());
                if reached {
                    best = Some((0.0, q));
                    break;
                }
                let e = weighted_error(arm, base, &q, p);
                if best.as_ref().is_none_or(|b| e < b.0) {
                    best = Some((e, q));
                }
            }
            solutions.push(best.map_or(p.start, |b| b.1));
        }
        solutions
    });
    summarise(
        spec,
        format!("k 0.32 JacobianIkSolver (multiplier {multiplier}, ≤ {tries} steps)"),
        seconds,
        &solutions,
        problems,
        arm,
        base,
    )
}

/// A 10 s sequence of two-arm and one-arm gestures with hand shapes, palm
/// orientations, straight and curved strokes and a nod: five gestures of
/// 2 s, each starting before the previous one has retracted.
pub fn ten_second_sequence() -> MovementPlan {
    let mut flat = [0.0; 20];
    flat[1] = 0.3;
    let mut fist = [0.0; 20];
    for f in 0..4 {
        fist[4 + 4 * f] = 1.4;
        fist[6 + 4 * f] = 1.5;
        fist[7 + 4 * f] = 1.0;
    }
    fist[0] = 0.6;
    fist[2] = 0.5;
    fist[3] = 0.6;
    let mut point = fist;
    point[4] = 0.0;
    point[6] = 0.0;
    point[7] = 0.0;
    let shapes = [flat, fist, point, flat, fist];
    let mut gestures = Vec::new();
    for (i, shape) in shapes.iter().enumerate() {
        let t = 2.0 * i as f64;
        let sync = SyncPoints::from_stroke(t, t + 0.5, t + 0.8, t + 1.1, t + 1.5, t + 2.2);
        let limbs = if i % 2 == 0 {
            Limbs::Both {
                dominant: Side::Right,
                symmetry: Some(Symmetry::LEFT_RIGHT),
            }
        } else {
            Limbs::Right
        };
        let mut g = PlannedGesture::new(&format!("g{i}"), limbs, sync);
        let lift = 0.05 * (i % 3) as f64;
        for side in limbs.sides() {
            let m = if side == Side::Right { 1.0 } else { -1.0 };
            let p = |x: f64, y: f64, z: f64| Vector3::new(x * m, y, z);
            let a = p(-0.25, 1.10 + lift, 0.30);
            let b = p(-0.10, 1.30 + lift, 0.38);
            g.constraints.push(TimedConstraint::new(
                side,
                TimeWindow::at(t + 0.5),
                ConstraintKind::HandLocation(a),
            ));
            let movement = if i % 2 == 0 {
                Movement::Linear {
                    start: None,
                    end: b,
                }
            } else {
                Movement::Curve {
                    start: None,
                    end: b,
                    normal: Vector3::z(),
                    shape: CurveShape::LeftC,
                    extent: 0.5,
                    roundness: 0.0,
                    skewedness: 0.0,
                    via: vec![p(-0.22, 1.25 + lift, 0.34)],
                }
            };
            g.constraints.push(TimedConstraint::new(
                side,
                TimeWindow::new(t + 0.5, t + 1.1),
                ConstraintKind::Movement(movement),
            ));
            g.constraints.push(TimedConstraint::new(
                side,
                TimeWindow::new(t + 0.5, t + 1.5),
                ConstraintKind::PalmNormal(Vector3::new(m, 0.0, 0.0)),
            ));
            g.constraints.push(TimedConstraint::new(
                side,
                TimeWindow::new(t + 0.5, t + 1.5),
                ConstraintKind::HandShape(*shape),
            ));
        }
        g.sort_constraints();
        gestures.push(g);
    }
    MovementPlan {
        gestures,
        head_movements: vec![PlannedHeadMovement {
            id: "nod".into(),
            kind: HeadMovementKind::Nod,
            amount: 0.15,
            repetitions: 2,
            sync: SyncPoints::from_stroke(4.6, 4.7, 5.0, 5.3, 5.5, 5.8),
        }],
        ..Default::default()
    }
}

/// Throughput of rendering the sequence at one frame rate.
pub struct Throughput {
    pub frames_per_render: usize,
    /// Agent-frames per second of the fastest and of the median render.
    pub best: f64,
    pub median: f64,
    pub warnings: usize,
}

/// Render the sequence `repeats` times at `fps` (planning, program
/// formation, IK every frame and the clip), timing each render.
pub fn throughput(body: &Body, fps: f64, repeats: usize) -> Throughput {
    let plan = ten_second_sequence();
    let mut rates = Vec::with_capacity(repeats);
    let mut frames = 0;
    let mut warnings = 0;
    for _ in 0..repeats {
        let t0 = Instant::now();
        match gestus_motor::render(&plan, body, fps) {
            Ok((clip, w)) => {
                let seconds = t0.elapsed().as_secs_f64();
                frames = clip.len();
                warnings = w.len();
                rates.push(frames as f64 / seconds);
            }
            Err(e) => panic!("the benchmark plan must render: {e}"),
        }
    }
    rates.sort_by(|a, b| b.total_cmp(a));
    Throughput {
        frames_per_render: frames,
        best: rates[0],
        median: rates[rates.len() / 2],
        warnings,
    }
}

/// Both solvers must see the same arm: k's forward kinematics of its chain
/// against gestus's at random postures.
pub fn check_same_chain<const N: usize>(ik: &ArmIk<N>, base: &ArmBase) {
    let arm = &ik.model;
    let chain = k_chain(arm, base);
    let mut rng = Lcg(77);
    for _ in 0..100 {
        let q = random_q(ik, &mut rng);
        if let Err(e) = chain.set_joint_positions(q.as_slice()) {
            panic!("k rejects a posture inside the limits: {e}");
        }
        let t = chain.end_transform();
        let s = arm.forward(base, &q);
        let dp = (Vector3::new(t.translation.x, t.translation.y, t.translation.z) - s.wrist).norm();
        let m = t.rotation.to_rotation_matrix();
        let mut dr = 0.0f64;
        for i in 0..3 {
            for j in 0..3 {
                dr = dr.max((m[(i, j)] - s.rotation[(i, j)]).abs());
            }
        }
        assert!(dp < 1e-12 && dr < 1e-12, "k's chain differs: {dp} m, {dr}");
    }
}

/// The usage text of the bench binary.
pub const USAGE: &str = "\
gestus-motor-bench: IK of gestus against the k crate, and whole-body render throughput

Usage: gestus-motor-bench [--help]

Prints one run's tables (Markdown) to stdout: IK rows that pair like with
like (one descent against one descent, the same restart postures for both,
gestus's production settings against k at the same tolerances on the same
9-DOF chain), the speed ratios computed from those rows, then agent-frames
per second rendering a 10 s two-arm sequence at 120 and 60 fps, and on a
30 s BML utterance the motor stage alone beside realizing it to a .bvh and
a .glb file (alternating rounds). The IK rows
are timed in 3 interleaved rounds and each row's fastest round counts, for
every solver alike. Takes about half a minute on one core; build with
--release.";

fn k_ratio(rows: &[IkRow], set: &str, posture: &str, gestus: &str) -> Option<(f64, f64, f64)> {
    let g = rows
        .iter()
        .find(|r| r.set == set && r.posture == posture && r.solver.starts_with(gestus))?;
    let k = rows
        .iter()
        .filter(|r| r.set == set && r.posture == posture && r.solver.starts_with("k "))
        .min_by(|a, b| a.micros_per_solve.total_cmp(&b.micros_per_solve))?;
    Some((
        k.micros_per_solve / g.micros_per_solve,
        g.micros_per_solve,
        k.micros_per_solve,
    ))
}

/// Run everything and print the tables.
pub fn run() {
    let body = Body::default();
    let arm7 = match Arm7::new(&body, BodySide::Right) {
        Ok(a) => a,
        Err(e) => panic!("the default body has a right arm: {e}"),
    };
    let arm9 = match Arm9::new(&body, BodySide::Right) {
        Ok(a) => a,
        Err(e) => panic!("the default body has a right arm: {e}"),
    };
    let rest = body.rest_pose();
    let base7 = arm7.base(&body, &rest);
    let base9 = arm9.base(&body, &rest);
    let mut ik = ArmIk::new(arm7.clone());
    ik.settings.position_tolerance = POSITION_TOLERANCE;
    ik.settings.angle_tolerance = ANGLE_TOLERANCE;
    let mut spring = ik.clone();
    spring.settings.force = ForceLaw::Spring;
    spring.settings.max_iterations = 20_000;
    // What `gestus realize` tracks with: the 9-DOF arm, default settings.
    let production = ArmIk::new(arm9.clone());
    assert_eq!(
        (
            production.settings.position_tolerance,
            production.settings.angle_tolerance
        ),
        (PRODUCTION_POSITION_TOLERANCE, PRODUCTION_ANGLE_TOLERANCE),
        "the production tolerances moved; update the bench"
    );
    check_same_chain(&ik, &base7);
    check_same_chain(&production, &base9);
    let near = near_problems(&ik, &base7, TARGETS);
    let far = far_problems(&ik, &base7, TARGETS);
    let near9 = near_problems(&production, &base9, TARGETS);
    let loose = |set, posture| RowSpec {
        set,
        posture,
        position_tolerance: POSITION_TOLERANCE,
        angle_tolerance: ANGLE_TOLERANCE,
    };
    // Warm caches and clocks before anything is timed.
    let _ = run_gestus(
        &ik,
        &base7,
        &far[..200],
        GestusMode::Global,
        "warm-up",
        loose("warm-up", "warm-up"),
    );
    let _ = run_k(
        &arm7,
        &base7,
        &far[..100],
        1.0,
        100,
        false,
        loose("warm-up", "warm-up"),
    );
    let single = GestusMode::Single { comfort_dt: 0.0 };
    let ik_rows = || {
        let mut rows = Vec::new();
        for (set, problems) in [("near pose", &near), ("random, from rest", &far)] {
            let one = loose(set, "one descent");
            rows.push(run_gestus(
                &ik,
                &base7,
                problems,
                single,
                "gestus eq. (1), compliant force",
                one,
            ));
            rows.push(run_gestus(
                &spring,
                &base7,
                problems,
                single,
                "gestus eq. (1), pure transpose + Buss step",
                one,
            ));
            rows.push(run_k(&arm7, &base7, problems, 0.5, 100, false, one));
            rows.push(run_k(&arm7, &base7, problems, 1.0, 100, false, one));
            let again = loose(set, "restarts");
            rows.push(run_gestus(
                &ik,
                &base7,
                problems,
                GestusMode::Global,
                "gestus eq. (1), compliant force",
                again,
            ));
            rows.push(run_k(&arm7, &base7, problems, 1.0, 100, true, again));
        }
        let prod = RowSpec {
            set: "near pose, 9 DOF",
            posture: "production",
            position_tolerance: PRODUCTION_POSITION_TOLERANCE,
            angle_tolerance: PRODUCTION_ANGLE_TOLERANCE,
        };
        rows.push(run_gestus(
            &production,
            &base9,
            &near9,
            GestusMode::Single {
                comfort_dt: PRODUCTION_COMFORT_DT,
            },
            "gestus as `realize` tracks (comfort step 1/60 s)",
            prod,
        ));
        rows.push(run_k(&arm9, &base9, &near9, 1.0, 100, false, prod));
        rows
    };
    // The solutions are deterministic, so the rounds differ in time only.
    let mut rows = ik_rows();
    for _ in 1..REPEATS {
        for (best, row) in rows.iter_mut().zip(ik_rows()) {
            if row.micros_per_solve < best.micros_per_solve {
                *best = row;
            }
        }
    }
    println!(
        "IK, right arm, position + orientation (the whole wrist frame), {TARGETS} targets per set, fastest of {REPEATS} interleaved rounds for every solver; 7-DOF shoulder→wrist at {:.1} mm / {:.1}°, production rows on the 9-DOF arm (clavicle + 7) at {} m / {} rad",
        POSITION_TOLERANCE * 1e3,
        ANGLE_TOLERANCE.to_degrees(),
        PRODUCTION_POSITION_TOLERANCE,
        PRODUCTION_ANGLE_TOLERANCE,
    );
    println!();
    println!("| set | starts | solver | µs/solve | success | mean / max position error (mm) | mean / max angle error (°) | limit violations | iterations |");
    println!("|---|---|---|---:|---:|---|---|---:|---:|");
    for r in &rows {
        println!(
            "| {} | {} | {} | {:.2} | {:.1} % | {:.4} / {:.4} | {:.4} / {:.4} | {} | {} |",
            r.set,
            r.posture,
            r.solver,
            r.micros_per_solve,
            100.0 * r.success,
            r.mean_position_mm,
            r.max_position_mm,
            r.mean_angle_deg,
            r.max_angle_deg,
            r.limit_violations,
            r.iterations.map_or("—".to_string(), |i| format!("{i:.1}"))
        );
    }
    println!();
    println!(
        "(errors over the solves that succeeded; success = both errors within the row's tolerance)"
    );
    println!();
    println!("Speed ratios from the rows above (the faster k setting of each pair against gestus's compliant force):");
    println!();
    println!("| set | starts | gestus µs/solve | k µs/solve | k / gestus |");
    println!("|---|---|---:|---:|---:|");
    for (set, posture) in [
        ("near pose", "one descent"),
        ("near pose", "restarts"),
        ("random, from rest", "one descent"),
        ("random, from rest", "restarts"),
        ("near pose, 9 DOF", "production"),
    ] {
        if let Some((ratio, g, k)) = k_ratio(&rows, set, posture, "gestus eq. (1), compliant")
            .or_else(|| k_ratio(&rows, set, posture, "gestus as"))
        {
            println!("| {set} | {posture} | {g:.2} | {k:.2} | {ratio:.1}× |");
        }
    }
    println!();
    println!("Whole-body throughput: a 10 s two-arm sequence with hand shapes (5 gestures, take-overs, a nod), planning + program formation + IK every frame + clip, one core, 15 renders each");
    println!();
    println!("| frame rate | frames per render | agent-frames/s (fastest) | agent-frames/s (median) | µs per agent-frame (fastest) | warnings |");
    println!("|---:|---:|---:|---:|---:|---:|");
    for fps in [120.0, 60.0] {
        let t = throughput(&body, fps, 15);
        println!(
            "| {fps} fps | {} | {:.0} | {:.0} | {:.2} | {} |",
            t.frames_per_render,
            t.best,
            t.median,
            1e6 / t.best,
            t.warnings
        );
    }
    println!();
    let rounds = 9;
    let formats = [gestus_export::Format::Bvh, gestus_export::Format::Glb];
    let (frames, rows) = end_to_end::end_to_end(&body, 60.0, rounds, &formats);
    println!("End to end: a 30 s BML utterance (12 APPEND blocks, a speech with a gesture bound to a word each; speech timed by the estimator), {frames} frames at 60 fps, {rounds} alternating rounds");
    println!();
    println!(
        "| what | agent-frames/s (fastest) | agent-frames/s (median) | ÷ motor stage (median) |"
    );
    println!("|---|---:|---:|---:|");
    let motor = rows.first().map_or(f64::NAN, |r| r.median);
    for r in &rows {
        println!(
            "| {} | {:.0} | {:.0} | {:.2} |",
            r.what,
            r.best,
            r.median,
            r.median / motor
        );
    }
}
