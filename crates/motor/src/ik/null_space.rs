//! The comfort flow within the task's null space, and settling on its rest.

use super::comfort::{normalised, power, side_span};
use super::descent::AT_LIMIT;
use super::goal::ArmGoal;
use super::linalg::damped_solve;
use super::{ArmIk, IkReport};
use crate::arm::{ArmBase, ArmQ, ArmState};

/// Damping of the pseudo-inverse in the null-space projector.
const NULL_DAMPING: f64 = 1e-8;

/// [`ArmIk::settle`] stops when the tracking comfort flow would move no DOF
/// faster than this, rad/s (8·10⁻⁵ rad per frame at 60 fps).
pub const SETTLED_DRIFT: f64 = 5e-3;

/// Most steps of [`ArmIk::settle`].
const SETTLE_ITERATIONS: usize = 30;

/// γ·dt of [`ArmIk::settle`]'s steps: long enough to be nearly Newton's.
const SETTLE_STEP: f64 = 1e3;

impl<const N: usize> ArmIk<N> {
    /// One comfort update: q ← q − γ·dt·(I − J⁺J)·∇C, J⁺ the damped
    /// pseudo-inverse of the task Jacobian, then clamped to the limits.
    pub fn comfort_step(&self, base: &ArmBase, goal: &ArmGoal, q: &mut ArmQ<N>, dt: f64) {
        if dt <= 0.0 || self.settings.comfort.rate <= 0.0 {
            return;
        }
        let state = self.model.forward(base, q);
        self.comfort_step_at(&state, goal, q, dt);
    }

    /// The comfort update with the forward kinematics of `q` already known.
    pub(super) fn comfort_step_at(
        &self,
        state: &ArmState<N>,
        goal: &ArmGoal,
        q: &mut ArmQ<N>,
        dt: f64,
    ) {
        let comfort = &self.settings.comfort;
        if dt <= 0.0 || comfort.rate <= 0.0 {
            return;
        }
        let Some(mut dq) = self.comfort_displacement(state, goal, q, comfort.rate * dt) else {
            return;
        };
        let largest = dq.amax();
        if largest > self.settings.max_step {
            dq *= self.settings.max_step / largest;
        }
        *q += dq;
        self.constrain(q);
    }

    /// One step of the comfort flow dq/dt = −γ·(I − J⁺J)·∇C over
    /// h = γ·dt, linearly implicit: the displacement minimises the model
    /// ∇Cᵀdq + ½·dqᵀ(∇²C + I/h)·dq subject to J·dq = 0, i.e.
    /// dq = −(D − D·Jᵀ(J·D·Jᵀ)⁻¹·J·D)·∇C with D = (∇²C + I/h)⁻¹ (diagonal,
    /// the cost being a sum of one-DOF terms). For h·∇²C ≪ 1 this is the
    /// explicit step −h·(I − J⁺J)·∇C; near a limit, where the cost's
    /// curvature is large, it stays stable instead of overshooting into a
    /// frame-to-frame oscillation (implicit Euler, e.g. Hairer & Wanner
    /// 1996, ch. IV). For h → ∞ it is the reduced Newton step of minimising
    /// C with the task held (Nocedal & Wright 2006, §18.1). The flow comes
    /// to rest where (I − J⁺J)·∇C = 0, for every h.
    fn comfort_displacement(
        &self,
        state: &ArmState<N>,
        goal: &ArmGoal,
        q: &ArmQ<N>,
        h: f64,
    ) -> Option<ArmQ<N>> {
        let comfort = &self.settings.comfort;
        let n = comfort.exponent;
        let mut root_d = ArmQ::<N>::zeros();
        let mut z = ArmQ::<N>::zeros();
        // The body's clearance adds its own gradient and (Gauss–Newton) curvature.
        let clear = self.clearance.as_ref().map(|c| c.cost(&self.model, state));
        for k in 0..N {
            let x = normalised(&self.model, q, k);
            let span = side_span(&self.model, q, k);
            let a = comfort.weights[k];
            let ax = x.abs();
            let mut gradient = a * n * power(ax, n - 1.0) * x.signum() / span;
            let mut curvature = (a * n * (n - 1.0) * power(ax, n - 2.0) / (span * span)).max(0.0);
            if let Some(c) = &clear {
                gradient += c.gradient[k];
                curvature += c.curvature[k];
            }
            let d = 1.0 / (curvature + 1.0 / h);
            // DOFs the shoulder rhythm drives are not the flow's to move.
            root_d[k] = if self.driven(k) { 0.0 } else { d.sqrt() };
            z[k] = root_d[k] * gradient;
        }
        let j = self.task_jacobian(state, q, goal);
        let mut dq = ArmQ::<N>::zeros();
        // DOFs at a limit that the flow would push further out are held
        // (an active set, as in the descent).
        for _pass in 0..3 {
            let mut js = j;
            for k in 0..N {
                js.column_mut(k).scale_mut(root_d[k]);
            }
            let zk = z.component_mul(&root_d.map(|r| if r > 0.0 { 1.0 } else { 0.0 }));
            let back = damped_solve(&js, NULL_DAMPING, &(js * zk))?;
            dq = -(zk - js.transpose() * back).component_mul(&root_d);
            let mut changed = false;
            for k in 0..N {
                if root_d[k] > 0.0
                    && ((q[k] <= self.model.lower[k] + AT_LIMIT && dq[k] < 0.0)
                        || (q[k] >= self.model.upper[k] - AT_LIMIT && dq[k] > 0.0))
                {
                    root_d[k] = 0.0;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        dq.iter().all(|v| v.is_finite()).then_some(dq)
    }

    /// The cost the null-space flow lowers: comfort plus the body's clearance.
    pub fn posture_cost(&self, base: &ArmBase, q: &ArmQ<N>) -> f64 {
        let comfort = self.settings.comfort.cost(&self.model, q);
        match &self.clearance {
            Some(c) => comfort + c.cost(&self.model, &self.model.forward(base, q)).value,
            None => comfort,
        }
    }

    /// The clearance part of [`ArmIk::posture_cost`] (0 when the arm is clear).
    pub(super) fn clearance_cost(&self, base: &ArmBase, q: &ArmQ<N>) -> f64 {
        self.clearance.as_ref().map_or(0.0, |c| {
            c.cost(&self.model, &self.model.forward(base, q)).value
        })
    }

    /// How fast (rad/s, the fastest DOF) the tracking comfort flow would
    /// move the arm at `q` for `goal`: 0 where it has come to rest.
    pub fn comfort_drift(&self, base: &ArmBase, goal: &ArmGoal, q: &ArmQ<N>) -> f64 {
        let rate = self.settings.comfort.rate;
        if rate <= 0.0 || !goal.is_finite() {
            return 0.0;
        }
        let dt = 1e-3;
        let state = self.model.forward(base, q);
        self.comfort_displacement(&state, goal, q, rate * dt)
            .map_or(0.0, |dq| dq.amax() / dt)
    }

    /// Solve for `goal` from `q` and move the arm along the task's null
    /// space to where the tracking comfort flow comes to rest: the comfort
    /// cost's local minimum with the goal held. A posture reached by a
    /// joint-space move and then tracked should be this one, or the flow's
    /// first frames move the arm at once.
    ///
    /// The flow's own step ([`ArmIk::comfort_step`]) with a long time step,
    /// i.e. nearly the reduced Newton step, each followed by a descent that
    /// restores the task and accepted only when the cost falls; stops when
    /// the flow's speed is below [`SETTLED_DRIFT`].
    pub fn settle(&self, base: &ArmBase, goal: &ArmGoal, q: &mut ArmQ<N>) -> IkReport {
        let (mut report, _) = self.descend(base, goal, q, false);
        let comfort = &self.settings.comfort;
        if !goal.is_finite() || comfort.rate <= 0.0 {
            return report;
        }
        let mut cost = self.posture_cost(base, q);
        for _ in 0..SETTLE_ITERATIONS {
            if self.comfort_drift(base, goal, q) <= SETTLED_DRIFT {
                break;
            }
            let state = self.model.forward(base, q);
            let Some(mut dq) = self.comfort_displacement(&state, goal, q, SETTLE_STEP) else {
                break;
            };
            let largest = dq.amax();
            if !largest.is_finite() || largest == 0.0 {
                break;
            }
            if largest > self.settings.max_step {
                dq *= self.settings.max_step / largest;
            }
            let mut accepted = false;
            let mut scale = 1.0;
            for _ in 0..8 {
                let mut trial = *q + dq * scale;
                self.constrain(&mut trial);
                let (r, _) = self.descend(base, goal, &mut trial, false);
                let c = self.posture_cost(base, &trial);
                let as_good = r.reached || r.position_error <= report.position_error + 1e-9;
                if as_good && c < cost {
                    *q = trial;
                    cost = c;
                    report = r;
                    accepted = true;
                    break;
                }
                scale *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        report
    }
}
