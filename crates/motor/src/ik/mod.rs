//! Inverse kinematics of one arm: the paper's equation (1),
//!
//! ```text
//! dq/dt = K·Jᵀ(q)·F(q) − ∇C(q)        (Kopp & Wachsmuth 2000, eq. 1)
//! ```
//!
//! integrated as a gradient flow. F is the force/torque that pulls the wrist
//! to its goal, C the comfort cost C(q) = Σ a_i·|δq_i|^n of deviations from
//! the rest posture (Cruse et al. 1990). Two force laws are offered
//! ([`ForceLaw`]):
//!
//! - `Spring`: F = e, the pure Jacobian transpose of Wolovich & Elliott
//!   (1984), with the step that minimises the linearised error along JᵀF
//!   (Buss 2004, eq. 7): α = ⟨e, JJᵀe⟩ / ⟨JJᵀe, JJᵀe⟩.
//! - `Compliant` (default): F = (JJᵀ + λ²I)⁻¹·e, the force whose transposed
//!   image moves the wrist straight along the error; JᵀF is then the damped
//!   least-squares step (Wampler 1986; Nakamura & Hanafusa 1986). It is still
//!   eq. (1), with a pose-dependent force, and converges in a few steps
//!   instead of hundreds.
//!
//! The comfort gradient is projected into the null space of the task,
//! −(I − J⁺J)·∇C, so it only moves the arm along its redundancy (the elbow
//! swivel and the clavicle) and leaves no residual hand error (LIFELIKE.md).
//! Joint limits are always respected: DOFs at a limit that the step would push
//! further out are removed from the Jacobian and the step is solved again
//! (an active set), and every update is clamped. The iteration stops when the
//! error is below tolerance, or when it stops decreasing (an unreachable goal:
//! the arm rests at the nearest posture it can reach).
//!
//! One concept a file: [`goal`] (what the hand must do), [`task`] (the error
//! and the task Jacobian), [`comfort`] (the comfort cost), [`descent`] (the
//! iteration towards the goal), [`null_space`] (the comfort flow within the
//! task's null space and settling), [`global`] (restarts), and [`linalg`]
//! (the small fixed-size solves the steps need).

mod comfort;
mod descent;
mod global;
mod goal;
mod linalg;
mod null_space;
mod task;
mod yielding;

pub use comfort::Comfort;
pub use global::RESTART_POSTURES_DEG;
pub use goal::{hand_orientation, ArmGoal, OrientationGoal};
pub use null_space::SETTLED_DRIFT;
pub use yielding::OrientationYield;

use crate::arm::{ArmBase, ArmModel, ArmQ, ArmState};
use crate::clearance::Clearance;
use crate::rhythm::ShoulderRhythm;

/// How the force F of equation (1) is formed from the error e.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ForceLaw {
    /// F = e with Buss's optimal step: the pure Jacobian transpose.
    Spring,
    /// F = (JJᵀ + λ²I)⁻¹·e: damped least squares through the transpose.
    Compliant { damping: f64 },
}

/// Settings of the solver.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSettings<const N: usize> {
    /// Stop when the wrist is this close to its goal, metres …
    pub position_tolerance: f64,
    /// … and the hand's orientation this close, radians.
    pub angle_tolerance: f64,
    /// Length that turns an angle error into a distance (m/rad), weighting
    /// orientation against position in the task.
    pub orientation_length: f64,
    pub force: ForceLaw,
    /// Largest change of any DOF in one step, radians (keeps the
    /// linearisation valid far from the goal).
    pub max_step: f64,
    /// Largest weighted error (metres) one step aims to remove: a far goal is
    /// approached along a straight line in task space, which keeps the arm
    /// out of limit traps (error clamping, Buss & Kim 2005).
    pub max_error_step: f64,
    /// A safety bound; the solver normally stops on tolerance or stall.
    pub max_iterations: usize,
    pub comfort: Comfort<N>,
    /// The hand's orientation gives way near the joint limits (a soft task
    /// in the position's null space, [`OrientationYield`]); `None`: an
    /// exact orientation wherever the arm can reach it.
    pub orientation_yield: Option<OrientationYield>,
}

impl<const N: usize> Default for IkSettings<N> {
    fn default() -> Self {
        IkSettings {
            position_tolerance: 1e-6,
            angle_tolerance: 1e-5,
            orientation_length: 0.1,
            force: ForceLaw::Compliant { damping: 2e-3 },
            max_step: 0.35,
            max_error_step: 0.05,
            max_iterations: 200,
            comfort: Comfort {
                weights: [1.0; N],
                exponent: 4.0,
                rate: 4.0,
            },
            orientation_yield: None,
        }
    }
}

/// The outcome of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkReport {
    /// Final distance of the wrist centre from its goal, metres.
    pub position_error: f64,
    /// Final orientation error, radians (0 for position-only goals).
    pub angle_error: f64,
    pub iterations: usize,
    /// Both errors are within tolerance. When false the arm holds the
    /// nearest posture the solver found (an unreachable goal).
    pub reached: bool,
}

/// The solver for one arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmIk<const N: usize> {
    pub model: ArmModel<N>,
    pub settings: IkSettings<N>,
    /// The clavicle driven by the humerus (9-DOF arms; `None`: a free joint).
    pub rhythm: Option<ShoulderRhythm>,
    /// What the arm keeps clear of (the rest of the body) this frame; its
    /// cost joins the comfort cost of the null-space flow.
    pub clearance: Option<Clearance>,
}

impl<const N: usize> ArmIk<N> {
    pub fn new(model: ArmModel<N>) -> Self {
        ArmIk {
            rhythm: None,
            clearance: None,
            model,
            settings: IkSettings::default(),
        }
    }

    /// The same solver with the clavicle's elevation driven by the humerus
    /// ([`ShoulderRhythm`]; 9-DOF arms only, a 7-DOF arm is unchanged).
    pub fn with_shoulder_rhythm(mut self) -> Self {
        self.rhythm = ShoulderRhythm::for_model(&self.model);
        self
    }

    /// The same solver with the hand's orientation yielding near the joint
    /// limits ([`OrientationYield`], its default parameters).
    pub fn with_orientation_yield(mut self) -> Self {
        self.settings.orientation_yield = Some(OrientationYield::default());
        self
    }

    /// Clamps `q` into the ranges of motion and sets the DOFs the shoulder
    /// rhythm drives.
    pub fn constrain(&self, q: &mut ArmQ<N>) {
        self.model.clamp(q);
        if let Some(r) = &self.rhythm {
            r.apply(q);
            self.model.clamp(q);
        }
    }

    /// Descent steps after a comfort step: one takes the wrist back onto its
    /// goal to rounding; with the shoulder rhythm (a coupling the Jacobian has
    /// only to first order) a second one does.
    fn comfort_settling_steps(&self, comforted: bool) -> usize {
        match (comforted, self.rhythm.is_some()) {
            (false, _) => 0,
            (true, false) => 1,
            (true, true) => 2,
        }
    }

    /// Whether DOF `k` is driven by the rhythm rather than solved for.
    pub(super) fn driven(&self, k: usize) -> bool {
        self.rhythm.is_some_and(|r| r.drives(k))
    }

    /// Solve for `goal` starting from `q` (warm start), writing the solution
    /// into `q`. `comfort_dt` > 0 first lets the comfort term act for that
    /// long (seconds; the frame time when tracking), within the task's null
    /// space. Never produces non-finite values: a non-finite goal leaves `q`
    /// as it was (clamped) and reports `reached: false`.
    pub fn solve(
        &self,
        base: &ArmBase,
        goal: &ArmGoal,
        q: &mut ArmQ<N>,
        comfort_dt: f64,
    ) -> IkReport {
        self.constrain(q);
        let comforted = goal.is_finite() && comfort_dt > 0.0 && self.settings.comfort.rate > 0.0;
        if comforted {
            self.comfort_step(base, goal, q, comfort_dt);
        }
        self.descend_at_least(base, goal, q, false, self.comfort_settling_steps(comforted))
            .0
    }

    /// One tracking frame: [`ArmIk::solve`] with the comfort flow, where
    /// `last` holds the forward kinematics of `q` from the previous frame
    /// (or `None`), saving one forward pass; it is updated to the solution's.
    pub fn track(
        &self,
        base: &ArmBase,
        goal: &ArmGoal,
        q: &mut ArmQ<N>,
        comfort_dt: f64,
        last: &mut Option<ArmState<N>>,
    ) -> IkReport {
        self.constrain(q);
        if goal.is_finite() {
            match last.as_ref() {
                Some(state) => self.comfort_step_at(state, goal, q, comfort_dt),
                None => self.comfort_step(base, goal, q, comfort_dt),
            }
        }
        let comforted = goal.is_finite() && comfort_dt > 0.0 && self.settings.comfort.rate > 0.0;
        let steps = self.comfort_settling_steps(comforted);
        let (mut report, mut state) = self.descend_at_least(base, goal, q, false, steps);
        if self.rhythm.is_some() && !report.reached && goal.is_finite() {
            // An orientation out of reach: the descent may leave the wrist
            // up to POSITION_SLACK off its place, and with the clavicle put
            // back on its rhythm after every step that rest wanders from
            // frame to frame (a hold drifted by 4 µm a frame). One
            // position-only step puts the wrist back to rounding.
            let (placed, placed_state) =
                self.descend_at_least(base, &ArmGoal::position(goal.position), q, false, 1);
            let state_now = placed_state.unwrap_or_else(|| self.model.forward(base, q));
            let err = self.error(&state_now, goal);
            report = IkReport {
                position_error: placed.position_error,
                angle_error: err.angle,
                iterations: report.iterations + placed.iterations,
                reached: self.converged(&err),
            };
            state = Some(state_now);
        }
        *last = state;
        report
    }
}
