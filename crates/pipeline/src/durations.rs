//! The motor stage's duration model offered to the planner: the planner
//! asks through its own trait ([`MotorDurations`]) and the pipeline answers
//! from `gestus_motor::path_shortfalls`, the same composition and body limits
//! the clip is rendered with. So the planner never depends on the motor stage.

use gestus_body::Body;
use gestus_motor::{behaviour_spans, path_shortfalls, MotorPlanSettings};
use gestus_plan::MovementPlan;
use gestus_planner::planning::{MotorDurations, MotorSpan, Retimed, Shortfall};
use gestus_planner::{Warning, WarningType};

/// The motor stage's durations on one body.
pub struct MotorModel<'a> {
    pub body: &'a Body,
    pub settings: MotorPlanSettings,
}

impl MotorDurations for MotorModel<'_> {
    fn shortfalls(&self, plan: &MovementPlan) -> Vec<Shortfall> {
        // A plan the motor stage refuses has no path to time; rendering
        // reports why.
        path_shortfalls(plan, self.body, &self.settings)
            .map(|all| {
                all.into_iter()
                    .map(|s| Shortfall {
                        behaviour: s.behaviour,
                        start: s.start,
                        planned_end: s.planned_end,
                        shortest_end: s.shortest_end,
                    })
                    .collect()
            })
            .unwrap_or_default()
    }

    fn spans(&self, plan: &MovementPlan) -> Vec<MotorSpan> {
        behaviour_spans(plan, self.body, &self.settings)
            .map(|all| {
                all.into_iter()
                    .map(|s| MotorSpan {
                        behaviour: s.behaviour,
                        start: s.start,
                        end: s.end,
                    })
                    .collect()
            })
            .unwrap_or_default()
    }
}

/// A re-timed gesture as a planning warning (what was asked, what is done).
pub fn retimed_warning(r: &Retimed, file: &str, id: String) -> Warning {
    Warning {
        kind: WarningType::CannotCreateBehavior,
        id,
        file: file.to_string(),
        pos: None,
        message: format!(
            "at {:.3} s: the movement asked to end at {:.3} s is faster than the body can move; it is re-timed to end {:.3} s later, and the prediction says so",
            r.start, r.planned_end, r.later_by
        ),
    }
}

#[cfg(test)]
mod tests {
    /// The scheduler's shortest preparation is the motor stage's hand
    /// transition: the two crates cannot see each other, so a change to one
    /// alone would predict preparations the hand does not keep.
    #[test]
    fn a_preparation_lasts_at_least_the_motor_stages_hand_transition() {
        assert_eq!(
            gestus_planner::schedule::timing::HAND_FORMING,
            gestus_motor::hand::HAND_TRANSITION
        );
    }
}
