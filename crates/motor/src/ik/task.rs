//! The task of the IK: the error of a posture against its goal (position;
//! orientation weighted by a length) and the task Jacobian.

use nalgebra::{Matrix3, SMatrix, Vector3, Vector6};

use super::goal::{ArmGoal, OrientationGoal};
use super::ArmIk;
use crate::arm::{rotation_vector, ArmQ, ArmState};

/// Error of one configuration against a goal: the weighted 6-vector
/// (position; orientation × length) and the two plain magnitudes.
pub(super) struct GoalError {
    pub(super) e: Vector6<f64>,
    pub(super) position: f64,
    pub(super) angle: f64,
    /// The barrier B(q) of the orientation's yield near the limits, m²
    /// (0 without it, or for a position-only goal).
    pub(super) barrier: f64,
}

impl GoalError {
    pub(super) fn weighted_norm(&self) -> f64 {
        self.e.norm()
    }

    /// The weighted orientation part's length; with the yield near the
    /// limits, √(2Φ) for Φ = ½|e₂|² + B, what the descent lowers.
    pub(super) fn orientation_norm(&self) -> f64 {
        let e2 = self.e.fixed_rows::<3>(3).norm_squared();
        (e2 + 2.0 * self.barrier).sqrt()
    }
}

impl<const N: usize> ArmIk<N> {
    pub(super) fn error(&self, state: &ArmState<N>, goal: &ArmGoal) -> GoalError {
        self.error_at(state, goal, self.settings.orientation_length)
    }

    /// [`ArmIk::error_at`] with the yield's barrier of `q` (for goals with
    /// an orientation).
    pub(super) fn judged(
        &self,
        state: &ArmState<N>,
        q: &ArmQ<N>,
        goal: &ArmGoal,
        l: f64,
    ) -> GoalError {
        let mut err = self.error_at(state, goal, l);
        if !matches!(goal.orientation, OrientationGoal::Free) {
            err.barrier = self.yield_cost(q);
        }
        err
    }

    /// The error with orientation weighted by the length `l`.
    pub(super) fn error_at(&self, state: &ArmState<N>, goal: &ArmGoal, l: f64) -> GoalError {
        let dp = goal.position - state.wrist;
        let w = match &goal.orientation {
            OrientationGoal::Free => Vector3::zeros(),
            OrientationGoal::Frame(r) => rotation_vector(&(r * state.rotation.transpose())),
            OrientationGoal::Direction { local, world } => {
                let d = state.rotation * local;
                let axis = d.cross(world);
                let s = axis.norm();
                let angle = s.atan2(d.dot(world));
                if s > 1e-12 {
                    axis * (angle / s)
                } else if angle > 1.0 {
                    // Opposite directions: any axis perpendicular to d.
                    perpendicular(&d) * angle
                } else {
                    Vector3::zeros()
                }
            }
        };
        GoalError {
            e: Vector6::new(dp.x, dp.y, dp.z, l * w.x, l * w.y, l * w.z),
            position: dp.norm(),
            angle: w.norm(),
            barrier: 0.0,
        }
    }

    /// The weighted task Jacobian (orientation rows × length; for a
    /// direction goal only the rotations that turn the direction count).
    pub(super) fn task_jacobian(
        &self,
        state: &ArmState<N>,
        q: &ArmQ<N>,
        goal: &ArmGoal,
    ) -> SMatrix<f64, 6, N> {
        self.task_jacobian_at(state, q, goal, self.settings.orientation_length)
    }

    /// The task Jacobian at `q`; with a shoulder rhythm the clavicle's columns
    /// are folded into the shoulder's (the clavicle follows them).
    pub(super) fn task_jacobian_at(
        &self,
        state: &ArmState<N>,
        q: &ArmQ<N>,
        goal: &ArmGoal,
        l: f64,
    ) -> SMatrix<f64, 6, N> {
        let mut j = state.jacobian();
        if let Some(r) = &self.rhythm {
            let e = r.elevation_index();
            r.couple(&mut j, q, self.model.lower[e], self.model.upper[e]);
        }
        match &goal.orientation {
            OrientationGoal::Free => {
                j.fixed_rows_mut::<3>(3).fill(0.0);
            }
            OrientationGoal::Frame(_) => {
                j.fixed_rows_mut::<3>(3).scale_mut(l);
            }
            OrientationGoal::Direction { local, .. } => {
                let d = state.rotation * local;
                let p = (Matrix3::identity() - d * d.transpose()) * l;
                let ang = p * j.fixed_rows::<3>(3);
                j.fixed_rows_mut::<3>(3).copy_from(&ang);
            }
        }
        j
    }
}

pub(super) fn perpendicular(d: &Vector3<f64>) -> Vector3<f64> {
    let helper = if d.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    d.cross(&helper).normalize()
}
