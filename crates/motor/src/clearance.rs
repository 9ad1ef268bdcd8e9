//! Keeping the arm out of the body: a cost on arm points inside the body's
//! capsules (`gestus_body::BodyShape`), added to the comfort cost, so the
//! null-space flow of the IK moves the elbow, forearm and hand out of the
//! torso, head, thighs and the other arm while the wrist stays on its goal
//! (a repulsive potential in the null space, Khatib 1986; Maciejewski &
//! Klein 1985 for obstacle avoidance of redundant arms through the null space).
//!
//! The points are the ones the analysis checks (LIFELIKE.md check 13: wrist,
//! mid-forearm, mid-hand) and the elbow, which is kept a few centimetres clear
//! of the torso (people hold the elbows out; an elbow touching the chest is
//! the "pinned" posture). The other arm's points are kept out of this arm's
//! upper arm and forearm, so two crossing arms both give way.
//!
//! The cost of a point at depth d (positive inside, metres) with clearance m
//! is w·((d + m)/s)³ for d + m > 0 (C2 at the surface), s the depth at which it
//! costs as much as a joint at its limit ([`DEPTH_SCALE`]).

pub use gestus_body::PlacedCapsule;
use gestus_body::{ArmPoint, Body, BodyPart, BodyShape, Pose, Side};
use nalgebra::Vector3;

use crate::arm::{ArmModel, ArmQ, ArmState};

/// Depth (metres) at which a point inside the body costs as much as one DOF
/// at its limit in the comfort cost (Cruse et al.'s U-shape is 1 there).
pub const DEPTH_SCALE: f64 = 0.02;

/// How far the elbow is kept from the torso's surface, as a fraction of
/// stature (≈ 3.5 cm for 1.75 m).
pub const ELBOW_CLEARANCE: f64 = 0.02;

/// What one arm must keep clear of during one frame, in world coordinates.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Clearance {
    /// Capsules of the rest of the body (trunk, head, thighs, the other arm).
    pub obstacles: Vec<PlacedCapsule>,
    /// Points of the other arm (wrist, mid-forearm, mid-hand) that this arm's
    /// upper arm and forearm must not swallow.
    pub foreign: Vec<Vector3<f64>>,
    /// Radii of this arm's upper-arm and forearm capsules, metres.
    pub own_radii: (f64, f64),
    /// The middle of the hand in the wrist frame (the analysis's mid-hand).
    pub hand_point: Vector3<f64>,
    /// Elbow clearance from the torso, metres.
    pub elbow_clearance: f64,
}

/// The cost's value, gradient and a diagonal curvature (Gauss–Newton) at one
/// posture.
pub struct ClearanceCost<const N: usize> {
    pub value: f64,
    pub gradient: ArmQ<N>,
    pub curvature: ArmQ<N>,
    /// The deepest arm point below the surface (metres, 0 when clear).
    pub deepest: f64,
}

impl Clearance {
    /// The cost at the posture whose forward kinematics is `state`.
    pub fn cost<const N: usize>(
        &self,
        model: &ArmModel<N>,
        state: &ArmState<N>,
    ) -> ClearanceCost<N> {
        let mut out = ClearanceCost {
            value: 0.0,
            gradient: ArmQ::<N>::zeros(),
            curvature: ArmQ::<N>::zeros(),
            deepest: 0.0,
        };
        let elbow_k = model.elbow_index();
        let shoulder_k = model.shoulder_index();
        let elbow = state.centres[elbow_k];
        let wrist = state.wrist;
        let shoulder = state.centres[shoulder_k];
        let hand = wrist + state.rotation * self.hand_point;
        // (point, DOFs before it move it, clearance, whether only the torso counts)
        let points = [
            (elbow, elbow_k, self.elbow_clearance, true),
            ((elbow + wrist) * 0.5, elbow_k + 1, 0.0, false),
            (wrist, elbow_k + 1, 0.0, false),
            (hand, N, 0.0, false),
        ];
        let mut add = |x: f64, dx: &dyn Fn(usize) -> f64, upto: usize| {
            let s = DEPTH_SCALE;
            out.value += (x / s).powi(3);
            for k in 0..upto {
                let d = dx(k);
                out.gradient[k] += 3.0 * x * x / (s * s * s) * d;
                out.curvature[k] += 6.0 * x / (s * s * s) * d * d;
            }
        };
        for (p, upto, margin, torso_only) in points {
            for c in &self.obstacles {
                if torso_only && !matches!(c.part, BodyPart::Torso) && margin > 0.0 {
                    continue;
                }
                let (depth, normal) = c.depth(&p);
                let extra = if matches!(c.part, BodyPart::Torso) {
                    margin
                } else {
                    0.0
                };
                let x = depth + extra;
                if x <= 0.0 {
                    continue;
                }
                if extra == 0.0 || depth > 0.0 {
                    out.deepest = out.deepest.max(depth);
                }
                // ∂depth/∂q_k = −n·(a_k × (p − c_k)).
                let dx = |k: usize| -normal.dot(&state.axes[k].cross(&(p - state.centres[k])));
                add(x, &dx, upto);
            }
        }
        // The other arm's points against this arm's capsules: the capsule's
        // nearest axis point a + t(b − a) moves with (1 − t)·J_a + t·J_b.
        let (upper_r, fore_r) = self.own_radii;
        for f in &self.foreign {
            for (a, b, r, ka, kb) in [
                (shoulder, elbow, upper_r, shoulder_k, elbow_k),
                (elbow, wrist, fore_r, elbow_k, elbow_k + 1),
            ] {
                let capsule = PlacedCapsule {
                    part: BodyPart::Torso,
                    a,
                    b,
                    radius: r,
                };
                let (depth, normal) = capsule.depth(f);
                if depth <= 0.0 {
                    continue;
                }
                out.deepest = out.deepest.max(depth);
                let ab = b - a;
                let t = ((f - a).dot(&ab) / ab.norm_squared().max(1e-300)).clamp(0.0, 1.0);
                // ∂depth/∂q_k = n·((1 − t)·a_k × (a − c_k) + t·a_k × (b − c_k)).
                let dx = |k: usize| {
                    let axis = state.axes[k];
                    let ja = if k < ka {
                        axis.cross(&(a - state.centres[k]))
                    } else {
                        Vector3::zeros()
                    };
                    let jb = if k < kb {
                        axis.cross(&(b - state.centres[k]))
                    } else {
                        Vector3::zeros()
                    };
                    normal.dot(&(ja * (1.0 - t) + jb * t))
                };
                add(depth, &dx, kb);
            }
        }
        out
    }
}

/// Width of the soft surface a goal inside the body is moved to, metres: the
/// push g(d) grows smoothly from 0 at d = −[`SURFACE_BLEND`] to d − … at
/// d = +[`SURFACE_BLEND`] (C3), so a path that enters the body slides along it
/// without a kink in its velocity.
pub const SURFACE_BLEND: f64 = 0.01;

/// How far the soft surface moves a point at signed depth `d`: 0 well outside,
/// `d` well inside (g′ = 10τ³ − 15τ⁴ + 6τ⁵ between, τ = (d + δ)/2δ).
fn surface_push(d: f64) -> f64 {
    let delta = SURFACE_BLEND;
    if d <= -delta {
        0.0
    } else if d >= delta {
        d
    } else {
        let t = (d + delta) / (2.0 * delta);
        2.0 * delta * t.powi(4) * (2.5 - 3.0 * t + t * t)
    }
}

/// Where a wrist goal inside the body was moved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovedGoal {
    pub position: Vector3<f64>,
    /// The part the goal was deepest in and how deep (metres).
    pub part: BodyPart,
    pub depth: f64,
}

impl Clearance {
    /// A wrist goal moved out of the body (trunk, head, thighs; not the
    /// other arm) onto its soft surface, the wrist centre kept the wrist's
    /// own radius (the forearm capsule's) off it; the goal itself when it is
    /// farther out.
    pub fn surface_goal(&self, goal: &Vector3<f64>) -> (Vector3<f64>, Option<MovedGoal>) {
        let mut p = *goal;
        let mut deepest: Option<(BodyPart, f64)> = None;
        // Twice: a push out of one capsule can end in a neighbour.
        for _ in 0..2 {
            for c in &self.obstacles {
                // The other arm moves: its forearm is kept off by the
                // null-space cost, not by moving this arm's goal (two goals
                // pushing each other made the hands of a two-handed
                // gesture jitter).
                if c.part.arm().is_some() {
                    continue;
                }
                let (d, n) = c.depth(&p);
                // The wrist centre stays its own radius off the surface, so
                // the wrist's skin, not its centre, meets the body's.
                let push = surface_push(d + self.own_radii.1);
                if push > 0.0 {
                    p += n * push;
                    if d > 0.0 && deepest.is_none_or(|(_, x)| d > x) {
                        deepest = Some((c.part, d));
                    }
                }
            }
        }
        let moved = deepest.map(|(part, depth)| MovedGoal {
            position: p,
            part,
            depth,
        });
        (p, moved)
    }
}

/// A body's shape and arm points, placed anew for every frame's pose.
#[derive(Debug, Clone)]
pub struct BodyClearance {
    shape: BodyShape,
    /// Each arm's points (left, right), as the analysis names them.
    points: [Vec<ArmPoint>; 2],
    own_radii: [(f64, f64); 2],
    hand_point: [Vector3<f64>; 2],
    elbow_clearance: f64,
}

impl BodyClearance {
    pub fn new(body: &Body) -> BodyClearance {
        let shape = body.shape();
        let radius = |part: BodyPart| {
            shape
                .capsules
                .iter()
                .find(|c| c.part == part)
                .map_or(0.0, |c| c.radius)
        };
        let sides = [Side::Left, Side::Right];
        let points = sides.map(|s| body.arm_points(s));
        let hand_point = std::array::from_fn(|i| {
            points[i]
                .iter()
                .find(|p| p.name.ends_with("mid_hand"))
                .map_or(Vector3::zeros(), |p| p.point.offset)
        });
        BodyClearance {
            own_radii: sides.map(|s| (radius(BodyPart::UpperArm(s)), radius(BodyPart::Forearm(s)))),
            shape,
            points,
            hand_point,
            elbow_clearance: ELBOW_CLEARANCE * body.stature(),
        }
    }

    /// What each arm (left, right) keeps clear of in `pose`.
    pub fn for_pose(&self, body: &Body, pose: &Pose) -> [Clearance; 2] {
        let frames = body.forward(pose);
        let placed = self.shape.place(body, &frames);
        let sides = [Side::Left, Side::Right];
        std::array::from_fn(|i| {
            let side = sides[i];
            Clearance {
                obstacles: placed
                    .iter()
                    .filter(|c| c.part.arm() != Some(side))
                    .copied()
                    .collect(),
                foreign: self.points[1 - i]
                    .iter()
                    .map(|p| body.point_position(&frames, &p.point))
                    .collect(),
                own_radii: self.own_radii[i],
                hand_point: self.hand_point[i],
                elbow_clearance: self.elbow_clearance,
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::Arm9;
    use gestus_body::{Body, Side};

    fn clearance_for(body: &Body, side: Side) -> Clearance {
        let frames = body.forward(&body.rest_pose());
        let obstacles = body
            .shape()
            .place(body, &frames)
            .into_iter()
            .filter(|c| c.part.arm() != Some(side))
            .collect();
        Clearance {
            obstacles,
            foreign: Vec::new(),
            own_radii: (0.026 * body.stature(), 0.018 * body.stature()),
            hand_point: Vector3::new(0.0, -0.05, 0.0),
            elbow_clearance: ELBOW_CLEARANCE * body.stature(),
        }
    }

    #[test]
    fn a_goal_inside_the_chest_moves_to_its_surface_smoothly() {
        let body = Body::default();
        let c = clearance_for(&body, Side::Right);
        let torso = c
            .obstacles
            .iter()
            .find(|c| c.part == BodyPart::Torso)
            .unwrap();
        let mid = (torso.a + torso.b) * 0.5;
        // A goal 6 cm inside the chest, in front.
        let inside = mid + Vector3::z() * (torso.radius - 0.06);
        let (p, moved) = c.surface_goal(&inside);
        let moved = moved.expect("inside");
        assert_eq!(moved.part, BodyPart::Torso);
        assert!((moved.depth - 0.06).abs() < 0.005, "{}", moved.depth);
        let depth_after = c
            .obstacles
            .iter()
            .map(|o| o.depth(&p).0)
            .fold(f64::NEG_INFINITY, f64::max);
        // The wrist's centre ends its own radius (the forearm's) off the
        // chest: the wrist's skin touches it.
        let skin = depth_after + c.own_radii.1;
        assert!(skin <= 0.0 && skin > -0.005, "{depth_after}");
        // Far outside: untouched; the push is continuous across the blend.
        let out = mid + Vector3::z() * (torso.radius + c.own_radii.1 + 0.1);
        assert_eq!(c.surface_goal(&out).0, out);
        let mut last = None;
        for i in 0..=400 {
            let d = -0.02 + 0.04 * i as f64 / 400.0;
            let g = surface_push(d);
            if let Some(l) = last {
                assert!(g >= l && g - l <= 1e-4 + 1e-12, "{d}: {l} -> {g}");
            }
            last = Some(g);
        }
    }

    #[test]
    fn the_gradient_matches_finite_differences_and_rest_is_clear() {
        let body = Body::default();
        let arm = Arm9::new(&body, Side::Right).unwrap();
        let base = arm.base(&body, &body.rest_pose());
        let c = clearance_for(&body, Side::Right);
        let rest = arm.rest_q();
        let at_rest = c.cost(&arm, &arm.forward(&base, &rest));
        assert_eq!(at_rest.value, 0.0, "the hanging arm is clear of the body");
        // Forearm across the chest: elbow flexed, humerus rotated inward
        // (the first such posture of a small grid that goes into the torso).
        let q = (0..6)
            .flat_map(|i| (0..6).map(move |j| (i, j)))
            .map(|(i, j)| {
                let mut q = rest;
                q[2] = 0.2 * i as f64;
                q[3] = -0.3;
                q[4] = 1.2;
                q[5] = 1.5 + 0.2 * j as f64;
                q
            })
            .find(|q| c.cost(&arm, &arm.forward(&base, q)).deepest > 0.01)
            .expect("a posture with the forearm in the chest");
        let here = c.cost(&arm, &arm.forward(&base, &q));
        assert!(here.value > 0.0 && here.deepest > 0.0, "{}", here.value);
        for k in 0..6 {
            let h = 1e-6;
            let (mut a, mut b) = (q, q);
            a[k] += h;
            b[k] -= h;
            let fd = (c.cost(&arm, &arm.forward(&base, &a)).value
                - c.cost(&arm, &arm.forward(&base, &b)).value)
                / (2.0 * h);
            let g = here.gradient[k];
            assert!(
                (g - fd).abs() <= 1e-4 * (1.0 + fd.abs()),
                "DOF {k}: {g} against {fd}"
            );
        }
    }
}
