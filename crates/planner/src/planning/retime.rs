//! Re-timing of strokes the body cannot perform as fast as planned (paper
//! §3.2: the planner "retrieves the minimal time each movement phase needs on
//! this body" and defers what cannot be done in time). A gesture whose path
//! is too fast gets the motor stage's shortest duration for it: the span of
//! the path is stretched to it and everything of the gesture after the span
//! moves later by the difference, so the prediction says what the body does.

use gestus_plan::{MovementPlan, PlannedGesture, SyncPoints};

use super::motor_durations::{MotorDurations, MotorSpan, Shortfall};

/// Rounds of asking and re-timing: each round settles the earliest path of
/// every gesture that is too fast (a later path of the same gesture starts
/// from where the earlier one really ends, so it is asked about again).
pub const RETIME_ROUNDS: usize = 16;

/// What re-timing changed for one gesture.
#[derive(Debug, Clone, PartialEq)]
pub struct Retimed {
    /// The gesture (plan id).
    pub behaviour: String,
    /// When the path starts and when the plan had it end (s).
    pub start: f64,
    pub planned_end: f64,
    /// How much later it ends now (s).
    pub later_by: f64,
}

/// A piecewise-linear map of time: `[a, b]` stretched to `[a, b2]`, later
/// times shifted by `b2 − b`.
#[derive(Debug, Clone, Copy)]
struct Stretch {
    a: f64,
    b: f64,
    b2: f64,
}

impl Stretch {
    fn of(s: &Shortfall) -> Stretch {
        Stretch {
            a: s.start,
            b: s.planned_end.max(s.start),
            b2: s.shortest_end,
        }
    }

    fn map(&self, t: f64) -> f64 {
        if t <= self.a {
            t
        } else if t <= self.b && self.b > self.a {
            self.a + (t - self.a) * (self.b2 - self.a) / (self.b - self.a)
        } else {
            t + (self.b2 - self.b)
        }
    }
}

fn warp_sync(s: &mut SyncPoints, w: &Stretch) {
    for t in [
        &mut s.start,
        &mut s.ready,
        &mut s.stroke_start,
        &mut s.stroke,
        &mut s.stroke_end,
        &mut s.relax,
        &mut s.end,
    ] {
        *t = w.map(*t);
    }
}

fn warp_gesture(g: &mut PlannedGesture, w: &Stretch) {
    warp_sync(&mut g.sync, w);
    for c in &mut g.constraints {
        c.window.start = w.map(c.window.start);
        c.window.end = w.map(c.window.end);
    }
    for k in &mut g.keyframes {
        for track in &mut k.tracks {
            for key in &mut track.keys {
                key.time = w.map(key.time);
            }
        }
    }
}

/// Re-times every gesture of `plan` whose wrist path the motor stage cannot
/// perform in time, until `model` finds none (at most [`RETIME_ROUNDS`]
/// rounds); returns what changed, in time order.
pub fn retime_plan(plan: &mut MovementPlan, model: &dyn MotorDurations) -> Vec<Retimed> {
    let mut changed: Vec<Retimed> = Vec::new();
    for _ in 0..RETIME_ROUNDS {
        let shortfalls = model.shortfalls(plan);
        if shortfalls.is_empty() {
            break;
        }
        let mut done: Vec<&str> = Vec::new();
        for s in &shortfalls {
            if done.contains(&s.behaviour.as_str()) {
                continue;
            }
            done.push(&s.behaviour);
            let Some(g) = plan.gestures.iter_mut().find(|g| g.id == s.behaviour) else {
                continue;
            };
            let w = Stretch::of(s);
            warp_gesture(g, &w);
            // The gaze and head parts of the gesture's template go with it.
            let part = format!("{}_", s.behaviour);
            for gz in plan.gazes.iter_mut().filter(|x| x.id.starts_with(&part)) {
                warp_sync(&mut gz.sync, &w);
            }
            for h in plan
                .head_movements
                .iter_mut()
                .filter(|x| x.id.starts_with(&part))
            {
                warp_sync(&mut h.sync, &w);
            }
            match changed.iter_mut().find(|r| r.behaviour == s.behaviour) {
                Some(r) => r.later_by += w.b2 - w.b,
                None => changed.push(Retimed {
                    behaviour: s.behaviour.clone(),
                    start: s.start,
                    planned_end: s.planned_end,
                    later_by: w.b2 - w.b,
                }),
            }
        }
    }
    changed.sort_by(|a, b| a.start.total_cmp(&b.start));
    changed
}

/// Widens `s` to cover `span`: an earlier start, a later end.
fn cover(s: &mut SyncPoints, span: &MotorSpan) {
    s.start = s.start.min(span.start);
    s.end = s.end.max(span.end);
}

/// Gives every gesture, head movement and gaze of `plan` the start and end
/// the motor stage moves the body between (`model`'s spans), where they lie
/// outside the plan's: the prediction then says when the body moves for it.
/// The motor stage plans the same motion from the widened times (its
/// preparation starts no later than the plan's start, a return phase as
/// long as the plan gives it), so asking again changes nothing.
pub fn cover_motor_spans(plan: &mut MovementPlan, model: &dyn MotorDurations) {
    for span in model.spans(plan) {
        let sync = plan
            .gestures
            .iter_mut()
            .find(|g| g.id == span.behaviour)
            .map(|g| &mut g.sync)
            .or_else(|| {
                plan.head_movements
                    .iter_mut()
                    .find(|h| h.id == span.behaviour)
                    .map(|h| &mut h.sync)
            })
            .or_else(|| {
                plan.gazes
                    .iter_mut()
                    .find(|g| g.id == span.behaviour)
                    .map(|g| &mut g.sync)
            });
        if let Some(s) = sync {
            cover(s, &span);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gestus_plan::{Limbs, TimeWindow};

    /// A model that wants every path of gesture "g" to last 1 s.
    struct OneSecond;

    impl MotorDurations for OneSecond {
        fn shortfalls(&self, plan: &MovementPlan) -> Vec<Shortfall> {
            plan.gestures
                .iter()
                .filter(|g| g.sync.stroke_end - g.sync.stroke_start < 1.0 - 1e-9)
                .map(|g| Shortfall {
                    behaviour: g.id.clone(),
                    start: g.sync.stroke_start,
                    planned_end: g.sync.stroke_end,
                    shortest_end: g.sync.stroke_start + 1.0,
                })
                .collect()
        }

        fn spans(&self, _plan: &MovementPlan) -> Vec<MotorSpan> {
            Vec::new()
        }
    }

    #[test]
    fn a_too_fast_stroke_is_stretched_and_what_follows_moves_later() {
        let sync = SyncPoints {
            start: 0.0,
            ready: 0.5,
            stroke_start: 0.5,
            stroke: 0.75,
            stroke_end: 1.0,
            relax: 1.2,
            end: 1.6,
        };
        let mut g = PlannedGesture::new("g", Limbs::Right, sync);
        g.constraints.push(gestus_plan::TimedConstraint::new(
            gestus_plan::Side::Right,
            TimeWindow::new(0.5, 1.0),
            gestus_plan::ConstraintKind::HandLocation(nalgebra::Vector3::zeros()),
        ));
        let mut plan = MovementPlan {
            gestures: vec![g],
            ..MovementPlan::default()
        };
        let changed = retime_plan(&mut plan, &OneSecond);
        assert_eq!(changed.len(), 1);
        assert!((changed[0].later_by - 0.5).abs() < 1e-12);
        let s = &plan.gestures[0].sync;
        // The preparation keeps its times, the stroke lasts 1 s with its
        // instant at the same fraction, the hold and retraction follow.
        assert_eq!((s.start, s.ready, s.stroke_start), (0.0, 0.5, 0.5));
        assert!((s.stroke - 1.0).abs() < 1e-12);
        assert!((s.stroke_end - 1.5).abs() < 1e-12);
        assert!((s.relax - 1.7).abs() < 1e-12 && (s.end - 2.1).abs() < 1e-12);
        let w = plan.gestures[0].constraints[0].window;
        assert!((w.start - 0.5).abs() < 1e-12 && (w.end - 1.5).abs() < 1e-12);
        // Asked again, the model is content.
        assert!(OneSecond.shortfalls(&plan).is_empty());
    }

    /// A model whose motor stage prepares "g" from 0.2 s and moves a gaze
    /// "z" until 2.3 s.
    struct Spans;

    impl MotorDurations for Spans {
        fn shortfalls(&self, _plan: &MovementPlan) -> Vec<Shortfall> {
            Vec::new()
        }

        fn spans(&self, _plan: &MovementPlan) -> Vec<MotorSpan> {
            let span = |behaviour: &str, start, end| MotorSpan {
                behaviour: behaviour.to_string(),
                start,
                end,
            };
            vec![span("g", 0.2, 1.5), span("z", 0.5, 2.3)]
        }
    }

    #[test]
    fn the_prediction_covers_what_the_motor_stage_moves() {
        let sync = |start, end| SyncPoints {
            start,
            ready: start + 0.1,
            stroke_start: start + 0.1,
            stroke: start + 0.2,
            stroke_end: start + 0.3,
            relax: end - 0.1,
            end,
        };
        let mut plan = MovementPlan {
            gestures: vec![PlannedGesture::new("g", Limbs::Right, sync(0.3, 1.6))],
            gazes: vec![gestus_plan::PlannedGaze {
                id: "z".into(),
                target: nalgebra::Vector3::zeros(),
                influence: gestus_plan::GazeInfluence::Head,
                sync: sync(0.5, 2.0),
            }],
            ..MovementPlan::default()
        };
        cover_motor_spans(&mut plan, &Spans);
        let g = &plan.gestures[0].sync;
        // Earlier where the motor starts earlier; the end it had is later.
        assert_eq!((g.start, g.ready, g.end), (0.2, 0.4, 1.6));
        let z = &plan.gazes[0].sync;
        assert_eq!((z.start, z.relax, z.end), (0.5, 1.9, 2.3));
    }
}
