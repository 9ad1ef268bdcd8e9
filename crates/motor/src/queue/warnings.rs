//! What a performance reports of goals it could not keep: out of reach, or
//! inside the body.

use gestus_body::BodyPart;

use crate::error::{MotorWarning, WarningKind};

#[derive(Debug, Clone)]
pub(super) struct Unreachable {
    pub(super) since: f64,
    pub(super) until: f64,
    pub(super) distance: f64,
    pub(super) angle: f64,
    pub(super) behaviour: String,
    /// "right" or "left", for the message.
    pub(super) arm: &'static str,
}

/// A time a wrist goal lay inside the body and was moved to its surface.
#[derive(Clone)]
pub(super) struct InsideBody {
    pub(super) since: f64,
    pub(super) until: f64,
    pub(super) depth: f64,
    pub(super) part: BodyPart,
    pub(super) behaviour: String,
}

/// A goal this deep in the body (metres) is warned about when moved out;
/// shallower is contact (LIFELIKE.md check 13 counts from 1 cm).
pub(super) const CONTACT_DEPTH: f64 = 0.01;

/// The warning for an interval with an arm's wrist goal inside the body.
pub(super) fn inside_warning(arm: &str, i: InsideBody) -> MotorWarning {
    MotorWarning {
        kind: WarningKind::Clamped,
        behaviour: i.behaviour,
        time: i.since,
        message: format!(
            "{arm} wrist goal inside the body ({}, up to {:.1} cm deep) from {:.3} s \
             to {:.3} s: moved to its surface",
            i.part.label(),
            i.depth * 100.0,
            i.since,
            i.until
        ),
        distance: i.depth,
    }
}

/// One warning for the unreachable intervals of one behaviour on one arm
/// (`us` is not empty, in time order).
pub(super) fn unreachable_warning(us: &[Unreachable]) -> MotorWarning {
    let intervals: Vec<String> = us
        .iter()
        .map(|u| format!("{:.3} s to {:.3} s", u.since, u.until))
        .collect();
    let distance = us.iter().map(|u| u.distance).fold(0.0, f64::max);
    let angle = us.iter().map(|u| u.angle).fold(0.0, f64::max);
    MotorWarning {
        kind: WarningKind::Unreachable,
        behaviour: us[0].behaviour.clone(),
        time: us[0].since,
        message: format!(
            "{} wrist goal out of reach from {}: the arm held the nearest posture \
             (wrist up to {:.1} mm and {:.1}° from its goal)",
            us[0].arm,
            intervals.join(" and "),
            distance * 1000.0,
            angle.to_degrees()
        ),
        distance,
    }
}
