//! Forming an arm's wrist path from the state it starts from, and the one
//! timing the two arms of a coupled gesture keep.

use gestus_trajectory::{
    compose, take_over, Composition, KinematicState, Stroke, Trajectory, TrajectoryError,
};

use super::{AnimationQueue, ArmProgram};
use crate::bimanual::agree;
use crate::error::{MotorWarning, WarningKind};

/// The stroke durations both arms' paths of one behaviour keep.
#[derive(Debug, Clone)]
pub(super) struct Agreement {
    pub(super) behaviour: String,
    pub(super) start: f64,
    pub(super) durations: Vec<f64>,
}

/// The other arm of a coupled behaviour, as seen by the arm forming its path.
pub(super) trait Partner {
    /// How this arm's pending wrist path of `behaviour` starting at `ts`
    /// would be formed; `None` if it has none.
    fn path_from(
        &self,
        queue: &AnimationQueue,
        behaviour: &str,
        ts: f64,
    ) -> Option<Result<(Composition, Option<TrajectoryError>), TrajectoryError>>;
}

/// What an arm sees of the other one when it starts a program.
pub(super) struct Shared<'p> {
    pub(super) partner: &'p dyn Partner,
    pub(super) agreed: &'p mut Vec<Agreement>,
}

/// What forming a wrist path starts from.
pub(super) struct Formation<'a> {
    pub(super) queue: &'a AnimationQueue,
    /// The wrist's state at the start.
    pub(super) state: &'a KinematicState,
    pub(super) moving: bool,
    pub(super) program: &'a ArmProgram,
    pub(super) ts: f64,
}

impl Formation<'_> {
    pub(super) fn attempt(&self, strokes: &[Stroke]) -> Result<Composition, TrajectoryError> {
        let options = &self.queue.settings.compose;
        if self.moving {
            take_over(self.state, strokes, options)
        } else {
            compose(self.state.position, strokes, options)
        }
    }

    /// The path with the planned timing or, where the body cannot keep it,
    /// with the first stroke's duration left to the body, then all of them;
    /// with the reason when the planned timing failed.
    pub(super) fn feasible(
        &self,
        strokes: &[Stroke],
    ) -> Result<(Composition, Option<TrajectoryError>), TrajectoryError> {
        let first = match self.attempt(strokes) {
            Ok(c) => return Ok((c, None)),
            Err(e) => e,
        };
        // The first stroke's timing may not suit the arm's motion at the
        // start (a take-over whose path would have to brake backwards): let
        // the body choose that stroke's duration. A single stroke that then
        // arrives early waits at its goal, which still meets the plan's time.
        let mut first_free = strokes.to_vec();
        first_free[0].duration = None;
        if let Ok(c) = self.attempt(&first_free) {
            return Ok((c, Some(first)));
        }
        let all_free: Vec<Stroke> = strokes
            .iter()
            .map(|s| Stroke {
                duration: None,
                ..*s
            })
            .collect();
        self.attempt(&all_free).map(|c| (c, Some(first)))
    }

    pub(super) fn planned_end(&self) -> f64 {
        self.program.expected_end(Some(self.state.position))
    }

    pub(super) fn cannot_form(&self, e: &TrajectoryError) -> MotorWarning {
        MotorWarning {
            kind: WarningKind::Unsupported,
            behaviour: self.program.behaviour.clone(),
            time: self.ts,
            message: format!("wrist path could not be formed ({e}); the hand holds its place"),
            distance: 0.0,
        }
    }
}

pub(super) fn form_path(
    f: &Formation,
    strokes: &[Stroke],
    warnings: &mut Vec<MotorWarning>,
) -> Option<Trajectory> {
    if strokes.is_empty() {
        return None;
    }
    match f.feasible(strokes) {
        Ok((c, why)) => {
            let trajectory = c.trajectory.starting_at(f.ts);
            if let Some(why) = why {
                let planned_end = f.planned_end();
                let late = trajectory.end_time() - planned_end;
                if strokes.len() > 1 || late > 1e-3 {
                    warnings.push(timing_warning(
                        f.program,
                        f.ts,
                        &why.to_string(),
                        trajectory.end_time(),
                        planned_end,
                    ));
                }
            }
            Some(trajectory)
        }
        Err(e) => {
            warnings.push(f.cannot_form(&e));
            None
        }
    }
}

/// A wrist path of a behaviour whose two arms keep one timing: formed as
/// alone, then — where either arm's path needs other durations than
/// planned — both with the durations [`agree`]d on, which the first arm to
/// start records for the second.
pub(super) fn form_coupled_path(
    f: &Formation,
    strokes: &[Stroke],
    shared: &mut Shared,
    warnings: &mut Vec<MotorWarning>,
) -> Option<Trajectory> {
    if strokes.is_empty() {
        return None;
    }
    let agreed = shared
        .agreed
        .iter()
        .find(|a| a.behaviour == f.program.behaviour && (a.start - f.ts).abs() < 1e-9)
        .map(|a| a.durations.clone());
    let own = f.feasible(strokes);
    let durations = match (&own, agreed) {
        (_, Some(d)) => d,
        (Ok((c, _)), None) => {
            let partner = shared
                .partner
                .path_from(f.queue, &f.program.behaviour, f.ts);
            let d = match &partner {
                Some(Ok((p, _))) => agree(c, p),
                _ => c.durations.clone(),
            };
            shared.agreed.push(Agreement {
                behaviour: f.program.behaviour.clone(),
                start: f.ts,
                durations: d.clone(),
            });
            d
        }
        (Err(_), None) => return form_path(f, strokes, warnings),
    };
    let planned: Vec<Option<f64>> = strokes.iter().map(|s| s.duration).collect();
    let as_planned = durations.len() == strokes.len()
        && planned
            .iter()
            .zip(&durations)
            .all(|(p, d)| p.is_some_and(|p| (p - d).abs() < 1e-9));
    if as_planned {
        if let Ok((c, None)) = &own {
            return Some(c.trajectory.clone().starting_at(f.ts));
        }
    }
    let fixed: Vec<Stroke> = if durations.len() == strokes.len() {
        strokes
            .iter()
            .zip(&durations)
            .map(|(s, d)| s.lasting(*d))
            .collect()
    } else {
        strokes.to_vec()
    };
    match f.attempt(&fixed) {
        Ok(c) => {
            let trajectory = c.trajectory.starting_at(f.ts);
            let planned_end = f.planned_end();
            if (trajectory.end_time() - planned_end).abs() > 1e-3 {
                let why = match &own {
                    Ok((_, Some(e))) => e.to_string(),
                    _ => "the other arm of this gesture needs longer, and both keep one timing"
                        .to_string(),
                };
                warnings.push(timing_warning(
                    f.program,
                    f.ts,
                    &why,
                    trajectory.end_time(),
                    planned_end,
                ));
            }
            Some(trajectory)
        }
        // The agreed timing does not suit this arm: it keeps its own.
        Err(_) => form_path(f, strokes, warnings),
    }
}

pub(super) fn timing_warning(
    program: &ArmProgram,
    ts: f64,
    why: &str,
    actual_end: f64,
    planned_end: f64,
) -> MotorWarning {
    MotorWarning {
        kind: WarningKind::Clamped,
        behaviour: program.behaviour.clone(),
        time: ts,
        message: format!(
            "wrist path timing not feasible ({why}); the path ends at {actual_end:.3} s instead of {planned_end:.3} s"
        ),
        distance: 0.0,
    }
}
