//! The motor stage's own duration model: how long each wrist path of a plan
//! must last on this body, by the same composition and body limits that
//! form the path when the clip is rendered ([`gestus_trajectory::compose`],
//! [`gestus_trajectory::BodyLimits`]). A planner asks it before committing
//! times, so that the motor stage never has to stretch a stroke and run late.

use gestus_body::{Body, Side as BodySide};
use gestus_plan::MovementPlan;
use gestus_trajectory::{compose, ComposeOptions, Stroke};
use nalgebra::Vector3;

use crate::error::MotorError;
use crate::head::{gaze_moves, head_movement_moves};
use crate::planner::{plan_programs, MotorPlanSettings};
use crate::queue::{AnimationQueue, ArmCommand, ArmProgram};

/// The arm programs of one side in the order they start, each with the
/// wrist position it starts from (rest, or where the previous one left it).
fn programs_in_order<'q>(
    queue: &'q AnimationQueue,
    body: &Body,
    side: BodySide,
) -> Vec<(&'q ArmProgram, Vector3<f64>)> {
    let model = queue.arm(side);
    let rest_pose = queue.rest();
    let rest = model.wrist_position(&model.base(body, rest_pose), &model.read(rest_pose));
    let mut programs: Vec<&ArmProgram> = queue.arm_programs(side).iter().collect();
    programs.sort_by(|a, b| a.start.total_cmp(&b.start));
    let mut at = rest;
    programs
        .into_iter()
        .map(|p| {
            let from = at;
            if let Some(end) = program_end_position(rest, p) {
                at = end;
            }
            (p, from)
        })
        .collect()
}

/// A wrist path that needs more time than the plan gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct PathShortfall {
    /// The behaviour (gesture id) whose program it is.
    pub behaviour: String,
    /// When the path starts (s).
    pub start: f64,
    /// When the plan has it end (s).
    pub planned_end: f64,
    /// The earliest it can end on this body (s).
    pub shortest_end: f64,
}

/// The shortest durations of `strokes` from `start` (at rest), each stroke no
/// shorter than planned: the body's minimum for the stroke's length between
/// its joins where the planned one is faster. `None` when even the body's own
/// pace cannot form the path (the motor stage then holds the hand).
pub fn shortest_strokes(
    start: Vector3<f64>,
    strokes: &[Stroke],
    options: &ComposeOptions,
) -> Option<Vec<f64>> {
    if compose(start, strokes, options).is_ok() {
        return Some(strokes.iter().map(|s| s.duration.unwrap_or(0.0)).collect());
    }
    // The path at the body's own pace gives every stroke's length.
    let free: Vec<Stroke> = strokes
        .iter()
        .map(|s| Stroke {
            duration: None,
            ..*s
        })
        .collect();
    let natural = compose(start, &free, options).ok()?;
    let mut lengths = Vec::with_capacity(strokes.len());
    let mut previous = 0.0;
    for j in &natural.joins {
        lengths.push(j.arc_length - previous);
        previous = j.arc_length;
    }
    lengths.push(natural.trajectory.length() - previous);
    let raised: Vec<Stroke> = strokes
        .iter()
        .zip(&lengths)
        .map(|(s, &l)| Stroke {
            duration: s
                .duration
                .map(|d| d.max(options.limits.minimum_duration(l) * (1.0 + 1e-9))),
            ..*s
        })
        .collect();
    match compose(start, &raised, options) {
        Ok(c) => Some(c.durations),
        // The velocity curve cannot meet the raised durations either: the
        // body's own pace, which it can.
        Err(_) => Some(natural.durations),
    }
}

/// Where a program leaves the wrist.
fn program_end_position(rest: Vector3<f64>, program: &ArmProgram) -> Option<Vector3<f64>> {
    match &program.command {
        ArmCommand::Joint { goal: Some(g), .. } => Some(g.position),
        ArmCommand::Joint { goal: None, .. } => Some(rest),
        ArmCommand::Path { strokes } => strokes.last().map(|s| match s.shape {
            gestus_trajectory::StrokeShape::Linear { to }
            | gestus_trajectory::StrokeShape::Curved { to, .. } => to,
        }),
    }
}

/// Every wrist path of `plan` that cannot be formed in the time the plan
/// gives it, with the earliest time it can end. Each path is composed from
/// where the previous program of its arm leaves the wrist.
pub fn path_shortfalls(
    plan: &MovementPlan,
    body: &Body,
    settings: &MotorPlanSettings,
) -> Result<Vec<PathShortfall>, MotorError> {
    let (queue, _) = plan_programs(plan, body, settings)?;
    let options = &queue.settings.compose;
    let mut out = Vec::new();
    for side in [BodySide::Left, BodySide::Right] {
        for (p, at) in programs_in_order(&queue, body, side) {
            if let ArmCommand::Path { strokes } = &p.command {
                let planned_end = p.expected_end(Some(at));
                if let Some(durations) = shortest_strokes(at, strokes, options) {
                    let shortest_end = p.start + durations.iter().sum::<f64>();
                    if shortest_end > planned_end + 1e-3 {
                        out.push(PathShortfall {
                            behaviour: p.behaviour.clone(),
                            start: p.start,
                            planned_end,
                            shortest_end,
                        });
                    }
                }
            }
        }
    }
    out.sort_by(|a, b| a.start.total_cmp(&b.start));
    Ok(out)
}

/// When the motor stage moves the body for one behaviour of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct BehaviourSpan {
    /// The gesture, head movement or gaze (its plan id).
    pub behaviour: String,
    /// The first motion for it (s).
    pub start: f64,
    /// The end of the last motion for it (s).
    pub end: f64,
}

fn widen(spans: &mut Vec<BehaviourSpan>, behaviour: &str, start: f64, end: f64) {
    match spans.iter_mut().find(|s| s.behaviour == behaviour) {
        Some(s) => {
            s.start = s.start.min(start);
            s.end = s.end.max(end);
        }
        None => spans.push(BehaviourSpan {
            behaviour: behaviour.to_string(),
            start,
            end,
        }),
    }
}

/// Every behaviour of `plan` with the span the motor stage moves the body
/// for it, from the programs the clip is rendered with: a gesture's arm
/// programs (its preparation, strokes and retraction) and hand orientation
/// transitions, a head movement's or gaze's head moves.
pub fn behaviour_spans(
    plan: &MovementPlan,
    body: &Body,
    settings: &MotorPlanSettings,
) -> Result<Vec<BehaviourSpan>, MotorError> {
    let (queue, _) = plan_programs(plan, body, settings)?;
    let mut spans = Vec::new();
    for side in [BodySide::Left, BodySide::Right] {
        for (p, at) in programs_in_order(&queue, body, side) {
            widen(&mut spans, &p.behaviour, p.start, p.expected_end(Some(at)));
        }
        for k in queue.orientation_keys(side) {
            widen(&mut spans, &k.behaviour, k.start, k.reach);
        }
    }
    let mut ignored = Vec::new();
    for h in &plan.head_movements {
        for m in head_movement_moves(body, h, &mut ignored)? {
            widen(&mut spans, &h.id, m.t0, m.t1);
        }
    }
    for g in &plan.gazes {
        for m in gaze_moves(body, queue.rest(), g, &mut ignored)? {
            widen(&mut spans, &g.id, m.t0, m.t1);
        }
    }
    Ok(spans)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stroke_too_fast_for_the_body_gets_the_bodys_minimum() {
        let options = ComposeOptions::default();
        let a = Vector3::new(0.0, 1.0, 0.3);
        let b = a + Vector3::new(0.6, 0.0, 0.0);
        // 0.6 m in 0.1 s: the body needs 1.875 · 0.6 / 3 = 0.375 s (peak speed).
        let fast = [Stroke::linear(b).lasting(0.1).stopping()];
        assert!(compose(a, &fast, &options).is_err());
        let d = shortest_strokes(a, &fast, &options).unwrap();
        assert!((d[0] - 0.375).abs() < 1e-3, "{d:?}");
        assert!(compose(a, &[Stroke::linear(b).lasting(d[0]).stopping()], &options).is_ok());
        // A feasible stroke keeps its duration.
        let slow = [Stroke::linear(b).lasting(0.8).stopping()];
        assert_eq!(shortest_strokes(a, &slow, &options).unwrap(), vec![0.8]);
    }
}
