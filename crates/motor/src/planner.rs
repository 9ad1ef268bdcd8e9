//! The motor planner (Kopp & Wachsmuth 2000, section 3.3): a MovementPlan
//! split by body part into motor programs for the animation queue.
//!
//! Per gesture and arm, in time order:
//! - **preparation** from `start` to the first location: a joint-space move
//!   (BDJP) when the arm is at rest, a Cartesian take-over when it is still
//!   moving from an earlier gesture;
//! - **strokes**: hand locations reached on time and held, movements as wrist
//!   paths formed by `gestus-trajectory` (consecutive segments of one group
//!   joined without stopping, each segment lasting its window);
//! - **orientation** keys from palm-normal, extended-finger, pointing and
//!   chop constraints, **hand shapes** as finger postures, both with
//!   stereotyped transitions that end when the constraint's window opens;
//! - **retraction** from `relax` to `end`: a joint-space move to the rest
//!   posture, unless the arm's next gesture starts before `relax`.
//!
//! Keyframes become DOF moves; head movements and gaze become head programs;
//! posture shifts are reported as unsupported.

use gestus_body::Side as BodySide;
use gestus_plan::Side;

mod arm_plan;
mod locations;
mod preparation;
mod programs;
mod reach;
mod settings;
mod strokes;

pub use programs::{plan_programs, render};
pub use settings::MotorPlanSettings;

fn body_side(side: Side) -> BodySide {
    match side {
        Side::Left => BodySide::Left,
        Side::Right => BodySide::Right,
    }
}

fn idx(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}
