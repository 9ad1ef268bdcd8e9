//! The hand's orientation gives way near the joint limits.
//!
//! With the shoulder girdle driven by the humerus ([`crate::rhythm`]) an arm
//! holding a palm direction has one DOF less, and where the orientation is
//! just within reach the descent drove the remaining DOFs onto their limits
//! (clavicle retraction, humeral rotation, ulnar deviation at once). There the
//! solution is not smooth in the goal: as the goal moves, DOFs lock and unlock
//! at their limits (the active set) and the posture kinks, which the wrist's
//! path shows as jerk.
//!
//! So the orientation is a soft task within the position's null space: the
//! descent lowers Φ(q) = ½·|e₂|² + B(q) there, e₂ the (length-weighted)
//! orientation error and B a barrier that is 0 farther than a margin m from
//! every limit and grows without bound at it,
//!
//! ```text
//! B(q) = β·Σ_k f(s_k),  f(s) = (1 − s)⁴/s for 0 < s < 1, 0 for s ≥ 1,
//! ```
//!
//! s_k the distance of DOF k to its nearer limit over m_k (an interior
//! penalty, Fiacco & McCormick 1968, with a C3 join at s = 1). The position
//! stays exact (the higher-priority task), the orientation meets its goal
//! wherever no DOF is within its margin, and near the limits it gives way by
//! as much as the barrier's pressure balances: L²·θ ≈ β·|f′(s)|/m (2° at
//! s = ½ with the defaults). The posture is then a smooth function of the
//! goal. The barrier acts only along the directions that turn the hand (the
//! range of J̃₂ᵀ), so it does not contend with the comfort flow, which moves
//! the arm in the null space of the whole task.

use nalgebra::{Matrix3, SMatrix, Vector3};

use super::ArmIk;
use crate::arm::ArmQ;

/// The barrier's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientationYield {
    /// β, square metres (the orientation error is in metres: radians × the
    /// orientation length).
    pub weight: f64,
    /// Largest margin m_k, radians …
    pub margin: f64,
    /// … and at most this fraction of the DOF's range.
    pub margin_fraction: f64,
}

impl Default for OrientationYield {
    fn default() -> Self {
        // β = 5.6·10⁻⁵ m²: with L = 0.1 m/rad and m = 0.2 rad the hand yields
        // 2° with a DOF half its margin (5.7°) from a limit, 33° at a fifth.
        OrientationYield {
            weight: 5.6e-5,
            margin: 0.2,
            margin_fraction: 0.2,
        }
    }
}

/// The smallest s the barrier is evaluated at (a DOF on its limit).
const NEAREST: f64 = 1e-3;

/// f(s) = (1 − s)⁴/s and its first two derivatives.
fn barrier(s: f64) -> (f64, f64, f64) {
    if s >= 1.0 {
        return (0.0, 0.0, 0.0);
    }
    let s = s.max(NEAREST);
    let u = 1.0 - s;
    let u2 = u * u;
    let value = u2 * u2 / s;
    let slope = -u2 * u * (1.0 + 3.0 * s) / (s * s);
    let curvature = u2 * (6.0 * s * s + 4.0 * s + 2.0) / (s * s * s);
    (value, slope, curvature)
}

/// The barrier's value, gradient and (diagonal) curvature at a posture.
pub(super) struct YieldTerms<const N: usize> {
    pub(super) value: f64,
    pub(super) gradient: ArmQ<N>,
    pub(super) curvature: ArmQ<N>,
}

impl<const N: usize> ArmIk<N> {
    /// B(q), ∇B and diag ∇²B over the DOFs the IK moves (none driven by the
    /// shoulder rhythm); `None` without [`super::IkSettings::orientation_yield`].
    pub(super) fn yield_terms(&self, q: &ArmQ<N>) -> Option<YieldTerms<N>> {
        let y = self.settings.orientation_yield?;
        let mut terms = YieldTerms {
            value: 0.0,
            gradient: ArmQ::<N>::zeros(),
            curvature: ArmQ::<N>::zeros(),
        };
        for k in 0..N {
            if self.driven(k) {
                continue;
            }
            let (lower, upper) = (self.model.lower[k], self.model.upper[k]);
            let m = (y.margin_fraction * (upper - lower)).min(y.margin);
            if m <= 0.0 {
                continue;
            }
            let (below, above) = (q[k] - lower, upper - q[k]);
            // Towards the nearer limit; the farther one is ≥ half the range away.
            let (s, sign) = if below < above {
                (below / m, 1.0)
            } else {
                (above / m, -1.0)
            };
            let (f, df, d2f) = barrier(s);
            terms.value += y.weight * f;
            terms.gradient[k] = sign * y.weight * df / m;
            terms.curvature[k] = y.weight * d2f / (m * m);
        }
        Some(terms)
    }

    /// B(q) alone (0 without the yield).
    pub(super) fn yield_cost(&self, q: &ArmQ<N>) -> f64 {
        self.yield_terms(q).map_or(0.0, |t| t.value)
    }
}

/// The orientation part of the prioritised step with the barrier: with
/// J̃₂ the orientation rows in the position's null space, M = (J̃₂J̃₂ᵀ + μI)⁻¹
/// and r the orientation error left after the position step, the step
/// J̃₂ᵀ·M·z moves the hand's orientation by z (to first order), and the
/// Gauss–Newton model of Φ along it, ½|z − r|² + ½zᵀGz + cᵀz with
/// G = M·J̃₂·H·J̃₂ᵀ·M and c = M·J̃₂·∇B, is least at
///
/// ```text
/// z = (I + G)⁻¹·(r − c)
/// ```
///
/// — the orientation error the step aims at, weighted down (by (I + G)⁻¹)
/// and offset (by c) as DOFs approach their limits. Without the barrier
/// z = r and this is the plain prioritised step.
pub(super) fn yielding_target<const N: usize>(
    j2n: &SMatrix<f64, 3, N>,
    m2: &Matrix3<f64>,
    r: &Vector3<f64>,
    terms: &YieldTerms<N>,
) -> Option<Vector3<f64>> {
    let weighted = SMatrix::<f64, 3, N>::from_fn(|i, k| j2n[(i, k)] * terms.curvature[k]);
    let g = m2 * (weighted * j2n.transpose()) * m2;
    let g = (g + g.transpose()) * 0.5;
    let c = m2 * (j2n * terms.gradient);
    let inverse = super::linalg::symmetric_inverse(&g, 1.0)?;
    Some(inverse * (r - c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_barrier_is_zero_beyond_its_margin_and_its_derivatives_match() {
        assert_eq!(barrier(1.0), (0.0, 0.0, 0.0));
        assert_eq!(barrier(3.0), (0.0, 0.0, 0.0));
        let h = 1e-6;
        for s in [0.05, 0.2, 0.5, 0.9, 0.999] {
            let (_, d, c) = barrier(s);
            let fd = (barrier(s + h).0 - barrier(s - h).0) / (2.0 * h);
            let cd = (barrier(s + h).1 - barrier(s - h).1) / (2.0 * h);
            assert!((d - fd).abs() < 1e-5 * fd.abs().max(1.0), "{s}: {d} {fd}");
            assert!((c - cd).abs() < 1e-5 * cd.abs().max(1.0), "{s}: {c} {cd}");
            assert!(d < 0.0 && c > 0.0);
        }
        // Unbounded at the limit.
        assert!(barrier(0.01).0 > 90.0);
    }

    use crate::arm::Arm9;
    use crate::ik::ArmGoal;
    use gestus_body::{Body, Side};

    /// The wrist frames of a posture whose ulnar deviation runs from −20° to
    /// −36° (its limit is −30°), the rest of the arm still, one a frame.
    fn goals_past_a_limit(arm: &Arm9, base: &crate::arm::ArmBase) -> Vec<ArmGoal> {
        let mut q = arm.rest_q();
        for (k, deg) in [(2, 40.0), (3, 20.0), (4, 10.0), (5, 80.0), (6, 30.0)] {
            q[k] = f64::to_radians(deg);
        }
        (0..=160)
            .map(|i| {
                q[8] = (-20.0 - 0.1 * i as f64).to_radians();
                let s = arm.forward(base, &q);
                ArmGoal::frame(s.wrist, s.rotation)
            })
            .collect()
    }

    #[test]
    fn the_hand_yields_near_a_limit_smoothly_and_keeps_its_place() {
        let body = Body::default();
        let arm = Arm9::new(&body, Side::Right).unwrap();
        let base = arm.base(&body, &body.rest_pose());
        let goals = goals_past_a_limit(&arm, &base);
        // Largest second difference of any DOF over the track, and the
        // largest position and angle errors.
        let run = |ik: &ArmIk<9>| {
            let mut q = ik.model.rest_q();
            ik.solve_global(&base, &goals[0], &mut q);
            let mut last = None;
            let (mut trail, mut kink, mut position, mut angle) =
                (Vec::new(), 0.0f64, 0.0f64, 0.0f64);
            for g in &goals {
                let r = ik.track(&base, g, &mut q, 0.0, &mut last);
                position = position.max(r.position_error);
                angle = angle.max(r.angle_error);
                trail.push(q);
            }
            for w in trail.windows(3) {
                kink = kink.max((w[2] - 2.0 * w[1] + w[0]).amax());
            }
            (kink, position, angle, trail[0])
        };
        let hard = ArmIk::new(arm.clone()).with_shoulder_rhythm();
        let soft = ArmIk::new(arm.clone())
            .with_shoulder_rhythm()
            .with_orientation_yield();
        let (hard_kink, hard_position, _, _) = run(&hard);
        let (soft_kink, soft_position, soft_angle, first) = run(&soft);
        // The wrist stays on its goal either way …
        assert!(
            hard_position < 1e-5 && soft_position < 1e-5,
            "{hard_position} {soft_position}"
        );
        // … far from the limit the hand meets its orientation exactly …
        let mut exact = first;
        let r = soft.solve(&base, &goals[0], &mut exact, 0.0);
        assert!(r.angle_error < 1e-4, "{r:?}");
        // … and past it, it gives way by a few degrees without a kink where
        // the hard task locks the deviation at its limit.
        assert!(
            soft_angle < 10f64.to_radians(),
            "{}",
            soft_angle.to_degrees()
        );
        assert!(
            soft_kink < 0.1 * hard_kink,
            "soft {soft_kink}, hard {hard_kink}"
        );
    }
}
