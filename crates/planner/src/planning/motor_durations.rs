//! What the planner asks the motor stage before it commits times: how long
//! each wrist path of a plan must last on this body, from where the hand
//! will be. The planner only knows this trait; the pipeline answers it from
//! the motor stage's own duration model, so that data still flows one way
//! (planner → plan → motor).

use gestus_plan::MovementPlan;

/// A wrist path that needs more time than the plan gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Shortfall {
    /// The gesture whose path it is (its plan id).
    pub behaviour: String,
    /// When the path starts (s).
    pub start: f64,
    /// When the plan has it end (s).
    pub planned_end: f64,
    /// The earliest it can end on this body (s).
    pub shortest_end: f64,
}

/// When the motor stage moves the body for one behaviour.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorSpan {
    /// The gesture, head movement or gaze (its plan id).
    pub behaviour: String,
    /// The first motion for it (s).
    pub start: f64,
    /// The end of the last motion for it (s).
    pub end: f64,
}

/// The motor stage's duration model, as the planner sees it.
pub trait MotorDurations {
    /// Every wrist path of `plan` that cannot be performed in the time the
    /// plan gives it, earliest first.
    fn shortfalls(&self, plan: &MovementPlan) -> Vec<Shortfall>;
    /// For each behaviour of `plan`, when the motor stage moves the body for
    /// it: a preparation that must start before the plan's `start` (a long
    /// way from rest), a return after the plan's `end` (a gaze without a
    /// return phase of its own).
    fn spans(&self, plan: &MovementPlan) -> Vec<MotorSpan>;
}
