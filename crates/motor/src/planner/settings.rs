//! Timing defaults of the motor planner.

use crate::hand::HAND_TRANSITION;
use crate::wrist::ORIENTATION_TRANSITION;

/// Timing defaults of the motor planner.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorPlanSettings {
    /// Orientation transition, seconds.
    pub orientation_transition: f64,
    /// Hand-shape transition, seconds.
    pub hand_transition: f64,
    /// Shortest preparation, seconds.
    pub min_preparation: f64,
    /// Shortest retraction, seconds.
    pub min_retraction: f64,
    /// Shortest move between two held locations, seconds.
    pub min_move: f64,
    /// How far a pointing arm reaches out, as a fraction of its length.
    pub pointing_reach: f64,
    /// Transition into the first key of a keyframed DOF, seconds.
    pub keyframe_lead_in: f64,
    /// Move wrist goals beyond the arm's reach onto it before forming the
    /// paths (`planner::reach`), with a warning; off, the arm tracks them
    /// as written and stops where the body does.
    pub goals_into_reach: bool,
}

impl Default for MotorPlanSettings {
    fn default() -> Self {
        MotorPlanSettings {
            orientation_transition: ORIENTATION_TRANSITION,
            hand_transition: HAND_TRANSITION,
            min_preparation: 0.15,
            min_retraction: 0.3,
            min_move: 0.1,
            pointing_reach: 0.8,
            keyframe_lead_in: 0.3,
            goals_into_reach: false,
        }
    }
}
