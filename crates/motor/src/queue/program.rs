//! Motor programs of an arm, as the planner hands them to the queue.

use gestus_body::Side;
use gestus_trajectory::{fitts_duration, Stroke, StrokeShape};
use nalgebra::Vector3;

use crate::ik::ArmGoal;

/// What an arm program does.
#[derive(Debug, Clone, PartialEq)]
pub enum ArmCommand {
    /// Move the wrist along these strokes, from wherever it is when the
    /// program starts (a C2 take-over when the arm is moving).
    Path { strokes: Vec<Stroke> },
    /// A joint-space move (BDJP) that ends at `end` (seconds) with the wrist
    /// at `goal`, or in the arm's rest posture when `goal` is `None`.
    Joint { end: f64, goal: Option<ArmGoal> },
}

/// A motor program for one arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmProgram {
    pub side: Side,
    /// Start time, seconds.
    pub start: f64,
    pub command: ArmCommand,
    /// The behaviour id from the plan, for warnings.
    pub behaviour: String,
}

impl ArmProgram {
    /// When the program is expected to end (strokes without a duration are
    /// estimated by the Fitts-type law).
    pub fn expected_end(&self, from: Option<Vector3<f64>>) -> f64 {
        match &self.command {
            ArmCommand::Joint { end, .. } => *end,
            ArmCommand::Path { strokes } => {
                let mut t = self.start;
                let mut prev = from;
                for s in strokes {
                    let to = match s.shape {
                        StrokeShape::Linear { to } | StrokeShape::Curved { to, .. } => to,
                    };
                    t += s.duration.unwrap_or_else(|| {
                        prev.map_or(0.5, |p| fitts_duration((to - p).norm()).max(0.1))
                    });
                    prev = Some(to);
                }
                t
            }
        }
    }
}
