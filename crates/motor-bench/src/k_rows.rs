//! The same IK rows for the `k` crate's `JacobianIkSolver` on the same
//! chain, targets, tolerances and restart postures.

use gestus_motor::{ArmBase, ArmIk, ArmModel, ArmQ};
use k::nalgebra as kna;
use nalgebra::{Matrix3, Vector3};

use crate::gestus_rows::{errors, summarise};
use crate::gestus_rows::{IkRow, RowSpec};
use crate::problems::random_q;
use crate::problems::{timed, Lcg, Problem};
use crate::settings::RESTART_POSTURES_DEG;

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
