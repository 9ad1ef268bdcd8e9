//! When and from where a gesture's preparation starts.

use gestus_body::Body;
use gestus_plan::{PlannedGesture, Side, TimedConstraint};
use gestus_trajectory::fitts_duration;
use nalgebra::Vector3;

use super::body_side;
use super::locations::{arm_locations, Location};
use super::reach::into_reach;
use super::settings::MotorPlanSettings;
use crate::queue::AnimationQueue;

/// The wrist's rest position of one arm.
pub(super) fn rest_wrist(queue: &AnimationQueue, body: &Body, side: Side) -> Vector3<f64> {
    let model = queue.arm(body_side(side));
    let rest = queue.rest();
    model.wrist_position(&model.base(body, rest), &model.read(rest))
}

/// When a gesture's preparation from rest would start on one arm (None if
/// it has no location there).
pub(super) fn preparation_start(
    queue: &AnimationQueue,
    body: &Body,
    g: &PlannedGesture,
    side: Side,
    s: &MotorPlanSettings,
) -> Option<f64> {
    let model = queue.arm(body_side(side));
    let rest = queue.rest();
    let base = model.base(body, rest);
    let rest_state = model.forward(&base, &model.read(rest));
    let shoulder = rest_state.centres[model.shoulder_index()];
    let (upper, fore) = model.segment_lengths();
    let mut constraints: Vec<&TimedConstraint> = g.constraints_for(side).collect();
    constraints.sort_by(|a, b| a.window.start.total_cmp(&b.window.start));
    let mut locations = arm_locations(&constraints, shoulder, upper + fore, s);
    if s.goals_into_reach {
        into_reach(&mut locations, shoulder, upper + fore);
    }
    preparation_window(
        locations.first(),
        Some(rest_state.wrist),
        f64::NEG_INFINITY,
        g.sync.start,
        s,
    )
    .map(|(start, _)| start)
}

/// The preparation's window (start, arrival) for a gesture whose first
/// location is `first`, from the wrist position `from` (None: unknown), for
/// an arm free from `earliest` on. The move lasts the Fitts-type time of its
/// distance (as a stroke between locations does), at least the shortest
/// preparation: it starts with the gesture or, when that leaves too little
/// time, earlier — not before the arm is free, unless even the shortest
/// preparation would not fit then (it then starts that long before the
/// location, and arrives late if the plan starts too early for it).
pub(super) fn preparation_window(
    first: Option<&Location>,
    from: Option<Vector3<f64>>,
    earliest: f64,
    gesture_start: f64,
    s: &MotorPlanSettings,
) -> Option<(f64, f64)> {
    let loc = first?;
    let reach = loc.start();
    let wanted = match (from, loc.first_point()) {
        (Some(a), Some(b)) => fitts_duration((b - a).norm()).max(s.min_preparation),
        _ => s.min_preparation,
    };
    let start = gesture_start.min(reach - wanted).max(earliest);
    Some(if reach - start < s.min_preparation {
        let start = (reach - s.min_preparation).max(0.0);
        (start, start + s.min_preparation)
    } else {
        (start, reach)
    })
}
