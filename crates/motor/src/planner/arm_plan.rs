//! One arm of one gesture: preparation, strokes, orientation keys, hand
//! shapes and retraction as motor programs.

use gestus_body::Body;
use gestus_plan::{ConstraintKind, Movement, PlannedGesture, Side, TimedConstraint};
use gestus_trajectory::{fitts_duration, Stroke};
use nalgebra::Vector3;

use super::body_side;
use super::locations::{arm_locations, pointing_location, static_location_at, Location};
use super::preparation::preparation_window;
use super::reach::into_reach;
use super::settings::MotorPlanSettings;
use super::strokes::{movement_strokes, stroke_profile};
use crate::bimanual::ArmTiming;
use crate::error::{MotorWarning, WarningKind};
use crate::hand::{shape_moves, ShapeTiming};
use crate::ik::ArmGoal;
use crate::queue::{AnimationQueue, ArmCommand, ArmProgram};
use crate::wrist::OrientationKey;

pub(super) struct ArmContext<'a> {
    pub(super) body: &'a Body,
    pub(super) side: Side,
    pub(super) gesture: &'a PlannedGesture,
    pub(super) settings: &'a MotorPlanSettings,
    /// When this arm's next gesture starts preparing (from rest).
    pub(super) next_start: Option<f64>,
    /// The arm is at rest when this gesture starts preparing.
    pub(super) idle: bool,
    /// Where the wrist comes from: the rest position for an idle arm, the
    /// previous gesture's last location otherwise.
    pub(super) from: Option<Vector3<f64>>,
    /// The preparation starts no earlier than this (the previous
    /// retraction's end, or the previous gesture's last location's end).
    pub(super) earliest: f64,
    /// From when this hand is free of the arm's previous gesture (its
    /// relax), for the first hand-shape transition.
    pub(super) hand_free: f64,
}

/// An orientation key before it goes into the queue.
#[derive(Debug, Clone, Copy)]
pub(super) struct PlannedKey {
    pub(super) reach: f64,
    pub(super) palm: Option<Vector3<f64>>,
    pub(super) finger: Option<Vector3<f64>>,
    /// A transition start other than the stereotyped one (a chop's beat).
    pub(super) start: Option<f64>,
}

impl PlannedKey {
    pub(super) fn new(
        reach: f64,
        palm: Option<Vector3<f64>>,
        finger: Option<Vector3<f64>>,
    ) -> Self {
        PlannedKey {
            reach,
            palm,
            finger,
            start: None,
        }
    }
}

/// How an arm's gesture ends.
#[derive(Debug, Clone, Copy)]
pub(super) struct ArmEnd {
    /// The arm is free again (its retraction's end, or the gesture's end
    /// when it does not retract).
    pub(super) free: f64,
    /// The last location's end (the relax, for a gesture that retracts).
    pub(super) released: f64,
    /// The last location, if the gesture has one.
    pub(super) last: Option<Vector3<f64>>,
    /// The arm returns to rest.
    pub(super) retracted: bool,
}

/// Plan one arm of one gesture, with the timing it shares with the other
/// arm (if any); also returns the timing this arm chose by itself.
pub(super) fn plan_arm(
    ctx: &ArmContext,
    shared: Option<&ArmTiming>,
    queue: &mut AnimationQueue,
    warnings: &mut Vec<MotorWarning>,
) -> (ArmEnd, ArmTiming) {
    let g = ctx.gesture;
    let side = ctx.side;
    let bside = body_side(side);
    let model = queue.arm(bside).clone();
    let rest_pose = queue.rest().clone();
    let base = model.base(ctx.body, &rest_pose);
    let rest_state = model.forward(&base, &model.read(&rest_pose));
    let shoulder = rest_state.centres[model.shoulder_index()];
    let (upper, fore) = model.segment_lengths();
    let id = g.id.clone();
    let s = ctx.settings;

    let mut constraints: Vec<&TimedConstraint> = g.constraints_for(side).collect();
    constraints.sort_by(|a, b| a.window.start.total_cmp(&b.window.start));

    let mut locations = arm_locations(&constraints, shoulder, upper + fore, s);
    if s.goals_into_reach {
        let moved = into_reach(&mut locations, shoulder, upper + fore);
        if moved > 0.0 {
            warnings.push(MotorWarning {
                kind: WarningKind::Clamped,
                behaviour: id.clone(),
                time: locations.first().map_or(g.sync.start, |l| l.start()),
                message: format!(
                    "{} wrist goal out of reach of the arm by up to {:.0} mm: the points \
                     beyond it are moved toward the shoulder onto its reach, and the hand \
                     keeps the plan's timing there",
                    match side {
                        Side::Left => "left",
                        Side::Right => "right",
                    },
                    moved * 1000.0
                ),
                distance: moved,
            });
        }
    }
    let location_at = |t: f64| -> Option<Vector3<f64>> { static_location_at(&locations, t) };

    // Orientation keys, merged when they share a reach time.
    let mut keys: Vec<PlannedKey> = Vec::new();
    let add_key = |key: PlannedKey, keys: &mut Vec<PlannedKey>| {
        if let Some(k) = keys
            .iter_mut()
            .find(|k| (k.reach - key.reach).abs() < 1e-9 && k.start == key.start)
        {
            k.palm = key.palm.or(k.palm);
            k.finger = key.finger.or(k.finger);
        } else {
            keys.push(key);
        }
    };
    // A hand orientation is reached with the hand's location: where the
    // wrist is still on its way to the location held over the constraint's
    // window (a move there that ends inside the window), the hand turns on
    // the way and arrives turned. Turned at the window's start instead, the
    // hand took the orientation meant for the ear while still at the hip.
    let arrival = |a: f64, b: f64| -> f64 {
        if location_at(a).is_some() {
            return a;
        }
        locations
            .iter()
            .find_map(|l| match l {
                Location::Static { start, .. } if *start > a && *start <= b + 1e-9 => Some(*start),
                _ => None,
            })
            .unwrap_or(a)
    };
    for c in &constraints {
        let (a, b) = (c.window.start, c.window.end);
        match &c.kind {
            ConstraintKind::PalmNormal(n) => {
                add_key(PlannedKey::new(arrival(a, b), Some(*n), None), &mut keys)
            }
            ConstraintKind::ExtendedFinger(f) => {
                add_key(PlannedKey::new(arrival(a, b), None, Some(*f)), &mut keys)
            }
            ConstraintKind::PointAt(target) => {
                let at = location_at(a).unwrap_or_else(|| {
                    pointing_location(target, shoulder, upper + fore, s.pointing_reach)
                });
                let dir = (target - at).try_normalize(1e-9);
                add_key(PlannedKey::new(a, None, dir), &mut keys);
            }
            ConstraintKind::Movement(Movement::Chop { from, to }) => {
                add_key(PlannedKey::new(a, None, Some(*from)), &mut keys);
                let mut beat = PlannedKey::new(b, None, Some(*to));
                beat.start = Some(a);
                add_key(beat, &mut keys);
            }
            _ => {}
        }
    }
    keys.sort_by(|x, y| x.reach.total_cmp(&y.reach));

    let own_preparation = preparation_window(
        locations.first(),
        ctx.from.or(Some(rest_state.wrist)),
        ctx.earliest,
        g.sync.start,
        s,
    );
    let preparation = shared.and_then(|t| t.preparation).or(own_preparation);

    // The retraction happens unless the next gesture would have to leave
    // for its location before the arm is back at rest: the arm then stays
    // and goes on from where it is (co-articulation).
    // It lasts the Fitts-type time of the way back (at least the shortest
    // retraction), or longer if the plan says so.
    let way_back = locations
        .last()
        .and_then(|l| match l {
            Location::Static { point, .. } => Some(*point),
            Location::Move { movement, .. } => movement.end_point(),
        })
        .map_or(0.0, |p| fitts_duration((p - rest_state.wrist).norm()));
    let mut timing = ArmTiming {
        preparation: own_preparation,
        earliest: ctx.earliest,
        moves: Vec::new(),
        way_back,
    };
    let way_back = shared.map_or(way_back, |t| t.way_back.max(way_back));
    let retraction_end = g
        .sync
        .end
        .max(g.sync.relax + s.min_retraction.max(way_back));
    let retract = ctx.next_start.is_none_or(|n| n >= retraction_end - 1e-9);

    // Orientation keys into the queue, each transition ending on its key.
    let mut previous_reach = f64::NEG_INFINITY;
    let orientation_at = |t: f64| {
        // The last key reached by t (or the first key, if none yet).
        let mut palm = None;
        let mut finger = None;
        for k in keys.iter().filter(|k| k.reach <= t + 1e-9) {
            palm = k.palm.or(palm);
            finger = k.finger.or(finger);
        }
        (palm, finger)
    };
    // An arm at rest starts turning the hand with its preparation, not
    // before: held at rest, the hand cannot take most orientations.
    let turn_from = match preparation {
        Some((start, _)) if ctx.idle => start,
        _ => f64::NEG_INFINITY,
    };
    for k in &keys {
        let start = k
            .start
            .unwrap_or(k.reach - s.orientation_transition)
            .max(previous_reach)
            .max(turn_from)
            .min(k.reach);
        queue.add_orientation(
            bside,
            OrientationKey {
                start,
                reach: k.reach,
                palm: k.palm,
                finger: k.finger,
                behaviour: id.clone(),
            },
        );
        previous_reach = k.reach;
    }

    // Hand shapes: each transition lasts the stereotyped time, starting no
    // earlier than the hand is free (the previous gesture's relax, or the
    // previous shape's time) — but never shorter than the shortest
    // preparation, taking over whatever the fingers still do then.
    let mut previous_shape = ctx.hand_free.min(g.sync.start);
    for c in &constraints {
        if let ConstraintKind::HandShape(posture) = &c.kind {
            let reach = c.window.start;
            let earliest = previous_shape
                .min(reach - s.min_preparation)
                .max(0.0)
                .min(reach);
            let timing = ShapeTiming {
                earliest,
                reach,
                transition: s.hand_transition,
            };
            queue.add_moves(shape_moves(ctx.body, bside, posture, timing, &id, warnings));
            previous_shape = c.window.start;
        }
    }

    // Arm programs.
    let mut current: Option<Vector3<f64>> = ctx.from;
    let mut previous_end = g.sync.start;
    let mut first = true;
    let mut i = 0;
    while i < locations.len() {
        let loc = locations[i].clone();
        let a = loc.start();
        // Reach the location's first point by its start.
        if let Some(p) = loc.first_point() {
            let needs_move = current.is_none_or(|c| (c - p).norm() > 1e-3);
            if needs_move {
                if first {
                    let (start, reach) = preparation.unwrap_or((g.sync.start.min(a), a));
                    if reach > a + 1e-9 {
                        warnings.push(MotorWarning {
                            kind: WarningKind::Clamped,
                            behaviour: id.clone(),
                            time: a,
                            message: format!(
                                "no time for the preparation: the hand arrives at {reach:.3} s instead of {a:.3} s"
                            ),
                            distance: 0.0,
                        });
                    }
                    let command = if ctx.idle {
                        let (palm, finger) = orientation_at(reach);
                        ArmCommand::Joint {
                            end: reach,
                            goal: Some(ArmGoal::hand(&model, p, palm, finger)),
                        }
                    } else {
                        ArmCommand::Path {
                            strokes: vec![Stroke::linear(p).lasting(reach - start).stopping()],
                        }
                    };
                    queue.add_arm(ArmProgram {
                        side: bside,
                        start,
                        command,
                        behaviour: id.clone(),
                    });
                } else {
                    let distance = current.map_or(0.2, |c| (c - p).norm());
                    let own = fitts_duration(distance).max(s.min_move);
                    timing.moves.push((a, own));
                    let wanted = shared
                        .and_then(|t| t.move_at(a))
                        .map_or(own, |w| w.max(own));
                    let mut start = (a - wanted).max(previous_end);
                    if a - start < s.min_move {
                        start = previous_end;
                    }
                    let duration = (a - start).max(s.min_move);
                    queue.add_arm(ArmProgram {
                        side: bside,
                        start,
                        command: ArmCommand::Path {
                            strokes: vec![Stroke::linear(p).lasting(duration).stopping()],
                        },
                        behaviour: id.clone(),
                    });
                }
                current = Some(p);
            }
        }
        first = false;
        match &loc {
            Location::Static { point, end, .. } => {
                current = Some(*point);
                previous_end = *end;
                i += 1;
            }
            Location::Move { .. } => {
                // Chain contiguous segments of one group into one path.
                let mut strokes = Vec::new();
                let mut j = i;
                let mut from = current;
                let mut chain_end = a;
                while let Some(Location::Move {
                    movement,
                    start,
                    end,
                    group,
                }) = locations.get(j)
                {
                    if j > i {
                        let Location::Move { group: g0, .. } = &locations[i] else {
                            break;
                        };
                        let contiguous = (*start - chain_end).abs() < 1e-6;
                        let declared_elsewhere = movement
                            .start_point()
                            .zip(from)
                            .is_some_and(|(s0, f)| (s0 - f).norm() > 1e-3);
                        if group != g0 || !contiguous || declared_elsewhere {
                            break;
                        }
                    }
                    let profile = stroke_profile(g.stroke_profile);
                    strokes.extend(
                        movement_strokes(movement, from, end - start)
                            .into_iter()
                            .map(|s| s.with_profile(profile)),
                    );
                    from = movement.end_point().or(from);
                    chain_end = *end;
                    j += 1;
                }
                if let Some(last) = strokes.last_mut() {
                    *last = last.stopping();
                }
                if !strokes.is_empty() {
                    queue.add_arm(ArmProgram {
                        side: bside,
                        start: a,
                        command: ArmCommand::Path { strokes },
                        behaviour: id.clone(),
                    });
                }
                current = from;
                previous_end = chain_end;
                i = j;
            }
        }
    }

    if !retract {
        let end = ArmEnd {
            free: g.sync.end,
            released: previous_end,
            last: current,
            retracted: false,
        };
        return (end, timing);
    }
    // The retraction starts at relax, or when the last location ends if a
    // (late) movement still runs then. It ends when the plan says, where
    // that leaves at least the shortest retraction: the planner timed it and
    // predicts the arm at rest then, so the Fitts-type time of the way back
    // (a comfortable pace, not the fastest) gives way to it. A plan without
    // a retraction of its own (end at relax) gets the way back's time.
    let relax = g.sync.relax.max(previous_end);
    let planned = g.sync.end - relax;
    let retraction_end = if planned >= s.min_retraction - 1e-9 {
        g.sync.end
    } else if g.sync.end > g.sync.relax + 1e-9 {
        relax + s.min_retraction
    } else {
        retraction_end.max(relax + s.min_retraction.max(way_back))
    };
    // Release the orientation, bring the hand and the arm back to rest.
    if !keys.is_empty() {
        queue.add_orientation(
            bside,
            OrientationKey {
                start: relax,
                reach: relax,
                palm: None,
                finger: None,
                behaviour: id.clone(),
            },
        );
    }
    let has_shape = constraints
        .iter()
        .any(|c| matches!(c.kind, ConstraintKind::HandShape(_)));
    if has_shape {
        let rest_hand = crate::hand::rest_posture(ctx.body, bside);
        let timing = ShapeTiming {
            earliest: relax,
            reach: retraction_end,
            transition: retraction_end - relax,
        };
        queue.add_moves(shape_moves(
            ctx.body, bside, &rest_hand, timing, &id, warnings,
        ));
    }
    let arm_moves = !locations.is_empty() || !keys.is_empty();
    if arm_moves {
        queue.add_arm(ArmProgram {
            side: bside,
            start: relax,
            command: ArmCommand::Joint {
                end: retraction_end,
                goal: None,
            },
            behaviour: id.clone(),
        });
    }
    let end = ArmEnd {
        free: retraction_end,
        released: relax,
        last: current,
        retracted: true,
    };
    (end, timing)
}
