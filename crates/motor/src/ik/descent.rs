//! The descent towards the goal: steps of equation (1) with step control,
//! task priority and the joint limits as an active set.

use nalgebra::{SMatrix, Vector6};

use super::goal::{ArmGoal, OrientationGoal};
use super::linalg::{position_step, prioritised_step};
use super::task::GoalError;
use super::{ArmIk, ForceLaw, IkReport};
use crate::arm::{ArmBase, ArmQ, ArmState};

/// When a goal's orientation cannot be met where its position can, the
/// descent settles on a compromise; it then continues with the orientation
/// weighted this much less, up to [`LOCATION_FIRST_STAGES`] times, so the
/// wrist reaches its place and the hand turns as near as the arm allows.
const LOCATION_FIRST_FACTOR: f64 = 0.1;
const LOCATION_FIRST_STAGES: usize = 4;

/// A DOF this near a limit counts as at it (radians).
pub(super) const AT_LIMIT: f64 = 1e-12;

/// While the wrist is within this many position tolerances of its goal, the
/// prioritised descent may let it wander that far to turn the hand (the
/// next steps bring it back).
pub(super) const POSITION_SLACK: f64 = 10.0;

/// With the orientation yielding near the limits, a step moving no DOF more
/// than this (radians) ends the descent: Φ is stationary.
const STATIONARY: f64 = 1e-9;

/// Iterations between the impatient descent's progress checks.
const PATIENCE: usize = 8;

impl<const N: usize> ArmIk<N> {
    /// Whether a trial error is better than the current one, and by how
    /// much (relative). The stacked spring law compares the weighted norm;
    /// the prioritised compliant law ranks the position first: a trial is
    /// better when the wrist comes nearer, or when it stays as near (or
    /// within [`POSITION_SLACK`] tolerances) and the hand turns nearer — so
    /// the descent never trades the location for the orientation.
    fn progress(&self, current: &GoalError, trial: &GoalError) -> Option<f64> {
        let relative = |now: f64, then: f64| (now - then) / now.max(1e-12);
        match self.settings.force {
            ForceLaw::Spring => {
                let (now, then) = (current.weighted_norm(), trial.weighted_norm());
                (then < now).then(|| relative(now, then))
            }
            ForceLaw::Compliant { .. } => {
                let slack = POSITION_SLACK * self.settings.position_tolerance;
                let (p_now, p_then) = (current.position, trial.position);
                let (o_now, o_then) = (current.orientation_norm(), trial.orientation_norm());
                let position_gain = relative(p_now, p_then);
                let orientation_gain = relative(o_now, o_then);
                if p_then < p_now && (p_now > slack || o_then <= o_now) {
                    Some(position_gain.max(orientation_gain))
                } else if p_then <= p_now.max(slack) && o_then < o_now {
                    Some(orientation_gain)
                } else {
                    None
                }
            }
        }
    }

    pub(super) fn converged(&self, err: &GoalError) -> bool {
        err.position <= self.settings.position_tolerance
            && err.angle <= self.settings.angle_tolerance
    }

    /// The largest fraction (≤ 1) of `dq` that keeps every DOF not yet at
    /// a limit inside its range.
    fn feasible_fraction(&self, q: &ArmQ<N>, dq: &ArmQ<N>) -> f64 {
        let mut fraction = 1.0f64;
        for k in 0..N {
            let room = if dq[k] > 0.0 {
                self.model.upper[k] - q[k]
            } else if dq[k] < 0.0 {
                self.model.lower[k] - q[k]
            } else {
                continue;
            };
            if room.abs() > AT_LIMIT {
                fraction = fraction.min(room / dq[k]);
            }
        }
        fraction
    }

    /// The step JᵀF for the force law, with locked DOFs removed.
    pub(super) fn step(
        &self,
        j: &SMatrix<f64, 6, N>,
        err: &GoalError,
        q: &ArmQ<N>,
    ) -> Option<ArmQ<N>> {
        let limit = self.settings.max_error_step;
        let clamp = |v: Vector6<f64>| {
            let n = v.norm();
            if n > limit {
                v * (limit / n)
            } else {
                v
            }
        };
        let e = clamp(err.e);
        let mut free: [bool; N] = std::array::from_fn(|k| !self.driven(k));
        let yielding = self.yield_terms(q);
        let mut dq = ArmQ::<N>::zeros();
        for _pass in 0..4 {
            let mut jf = *j;
            for (k, &f) in free.iter().enumerate() {
                if !f {
                    jf.column_mut(k).fill(0.0);
                }
            }
            dq = match self.settings.force {
                ForceLaw::Compliant { damping } => {
                    prioritised_step(&jf, damping * damping, &e, yielding.as_ref())?
                }
                ForceLaw::Spring => {
                    let g = jf.transpose() * e;
                    let jg = jf * g;
                    let denom = jg.norm_squared();
                    if denom <= 1e-300 {
                        return Some(ArmQ::<N>::zeros());
                    }
                    // Buss (2004), eq. 7: the step minimising |e − α·J·Jᵀe|.
                    g * (e.dot(&jg) / denom)
                }
            };
            let mut changed = false;
            for k in 0..N {
                if free[k]
                    && ((q[k] <= self.model.lower[k] + AT_LIMIT && dq[k] < 0.0)
                        || (q[k] >= self.model.upper[k] - AT_LIMIT && dq[k] > 0.0))
                {
                    free[k] = false;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        Some(dq)
    }

    /// The descent of [`ArmIk::solve`]. `impatient` gives up early when the
    /// error stops shrinking quickly (a start caught by the limits), for the
    /// global solve's restarts.
    pub(super) fn descend(
        &self,
        base: &ArmBase,
        goal: &ArmGoal,
        q: &mut ArmQ<N>,
        impatient: bool,
    ) -> (IkReport, Option<ArmState<N>>) {
        self.descend_at_least(base, goal, q, impatient, 0)
    }

    /// [`ArmIk::descend`] with at least `min_steps` steps even when the goal is already
    /// within tolerance: after a comfort step, one more step takes the wrist back onto
    /// its goal (to rounding) instead of letting it drift until the error reaches the
    /// tolerance and is corrected at once — a saw-tooth of 0.5 µm jumps in a hold.
    pub(super) fn descend_at_least(
        &self,
        base: &ArmBase,
        goal: &ArmGoal,
        q: &mut ArmQ<N>,
        impatient: bool,
        min_steps: usize,
    ) -> (IkReport, Option<ArmState<N>>) {
        self.constrain(q);
        if !goal.is_finite() {
            let report = IkReport {
                position_error: f64::INFINITY,
                angle_error: f64::INFINITY,
                iterations: 0,
                reached: false,
            };
            return (report, None);
        }
        let mut state = self.model.forward(base, q);
        let mut l = self.settings.orientation_length;
        let mut stage = 0;
        let oriented = !matches!(goal.orientation, OrientationGoal::Free);
        let (prioritised, damping2) = match self.settings.force {
            ForceLaw::Compliant { damping } => (true, damping * damping),
            ForceLaw::Spring => (false, 0.0),
        };
        let mut err = self.judged(&state, q, goal, l);
        let mut iterations = 0;
        let mut stalls = 0;
        let mut checkpoint = err.weighted_norm();
        // Near a limit (the barrier > 0) the orientation yields: the descent
        // goes on to where Φ is stationary, even from an exact orientation.
        while (!self.converged(&err) || err.barrier > 0.0 || iterations < min_steps)
            && iterations < self.settings.max_iterations
        {
            iterations += 1;
            if impatient && iterations % PATIENCE == 0 {
                let now = err.weighted_norm();
                if now > 0.7 * checkpoint {
                    break;
                }
                checkpoint = now;
            }
            let j = self.task_jacobian_at(&state, q, goal, l);
            let Some(mut dq) = self.step(&j, &err, q) else {
                break;
            };
            let largest = dq.amax();
            if !largest.is_finite() || largest == 0.0 {
                break;
            }
            if err.barrier > 0.0
                && err.position <= self.settings.position_tolerance
                && largest <= STATIONARY
                && iterations > min_steps
            {
                break;
            }
            if largest > self.settings.max_step {
                dq *= self.settings.max_step / largest;
            }
            if prioritised {
                // Stop the step where the first free DOF meets its limit
                // (it is locked from the next step on): clamping it instead
                // would bend the step out of the position's null space.
                let reach = self.feasible_fraction(q, &dq);
                if reach < 1.0 {
                    dq *= reach;
                }
            }
            // Backtrack until the error decreases. The prioritised law falls
            // back on the position-only step when turning the hand costs
            // too much position: the wrist gets back first.
            let mut accepted = false;
            let wants_fallback =
                prioritised && oriented && err.position > self.settings.position_tolerance;
            let fallback = || {
                let mut jp = j;
                jp.fixed_rows_mut::<3>(3).fill(0.0);
                let mut ep = GoalError {
                    e: err.e,
                    position: err.position,
                    angle: err.angle,
                    barrier: 0.0,
                };
                ep.e.fixed_rows_mut::<3>(3).fill(0.0);
                self.step(&jp, &ep, q).map(|mut d| {
                    let largest = d.amax();
                    if largest > self.settings.max_step {
                        d *= self.settings.max_step / largest;
                    }
                    d * self.feasible_fraction(q, &d)
                })
            };
            let directions = std::iter::once(Some(dq)).chain(
                std::iter::once(())
                    .filter(|_| wants_fallback)
                    .map(|_| fallback()),
            );
            'directions: for direction in directions.flatten() {
                let mut scale = 1.0;
                for _ in 0..5 {
                    let mut trial = *q + direction * scale;
                    self.constrain(&mut trial);
                    let mut trial_state = self.model.forward(base, &trial);
                    let mut trial_err = self.judged(&trial_state, &trial, goal, l);
                    let mut gain = self.progress(&err, &trial_err);
                    if gain.is_none() && prioritised && oriented {
                        // Turning the hand moves the wrist to second order:
                        // one position-only step from the trial takes that
                        // back before it is judged again (a second-order
                        // correction, Nocedal & Wright 2006, §15.4).
                        // The position rows of the task Jacobian (the
                        // shoulder rhythm's coupling folded in).
                        let jt = self.task_jacobian_at(
                            &trial_state,
                            &trial,
                            &ArmGoal::position(goal.position),
                            l,
                        );
                        if let Some(fix) = position_step(&jt, &trial_err, damping2) {
                            let mut fixed = trial + fix;
                            self.constrain(&mut fixed);
                            let fixed_state = self.model.forward(base, &fixed);
                            let fixed_err = self.judged(&fixed_state, &fixed, goal, l);
                            if let Some(g) = self.progress(&err, &fixed_err) {
                                (trial, trial_state, trial_err, gain) =
                                    (fixed, fixed_state, fixed_err, Some(g));
                            }
                        }
                    }
                    if let Some(gain) = gain {
                        *q = trial;
                        state = trial_state;
                        err = trial_err;
                        accepted = true;
                        // A goal out of reach: the error settles above tolerance.
                        if gain < 1e-7 {
                            stalls += 1;
                        } else {
                            stalls = 0;
                        }
                        break 'directions;
                    }
                    scale *= 0.5;
                }
            }
            if !accepted || stalls >= 3 {
                // Settled short of the goal: if the wrist is not in place,
                // let the location come first and go on.
                if oriented
                    && matches!(self.settings.force, ForceLaw::Spring)
                    && err.position > self.settings.position_tolerance
                    && stage < LOCATION_FIRST_STAGES
                {
                    stage += 1;
                    l *= LOCATION_FIRST_FACTOR;
                    err = self.judged(&state, q, goal, l);
                    stalls = 0;
                    checkpoint = err.weighted_norm();
                    continue;
                }
                break;
            }
        }
        let report = IkReport {
            position_error: err.position,
            angle_error: err.angle,
            iterations,
            reached: self.converged(&err),
        };
        (report, Some(state))
    }
}
