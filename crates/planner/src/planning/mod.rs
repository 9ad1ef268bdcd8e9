//! Gesture planning proper (paper §3.2): after scheduling, every behaviour
//! that will run becomes part of one `gestus_plan::MovementPlan` — gestures
//! and pointing from their gestuary templates (selected by lexeme or
//! function, the limb chosen by the scheduler, variables bound from the
//! scene), head movements, gaze and posture shifts directly.

pub mod conditions;
pub mod motor_durations;
pub mod retime;
pub mod scene;
pub mod templates;
pub mod variation;

use gestus_body::Body;
use gestus_gestuary::{Lexicon, Timing};
use gestus_plan::{
    GazeInfluence, HeadMovementKind, Limbs, MovementPlan, PlannedGaze, PlannedHeadMovement,
    PlannedPostureShift, SyncPoints,
};
use gestus_speech::{SpeechProvider, VoiceOptions};
use nalgebra::{Rotation3, Vector3};

use crate::bml::{BehaviourKind, Document, GazeSpec, HandMode, HeadLexeme, Influence};
use crate::diagnostics::{Warning, WarningType};
use crate::schedule::gesture_timing::{behaviour_mode, rest_wrists};
use crate::schedule::{schedule, Arm, Hands, Realization, SchedulerContext};
pub use conditions::Conditions;
pub use motor_durations::{MotorDurations, MotorSpan, Shortfall};
pub use retime::{cover_motor_spans, retime_plan, Retimed};
pub use scene::{Scene, SceneError};
pub use templates::TemplateTimer;

/// Peak angle of a head movement of BML `amount` 1 (radians, 20°); amount
/// scales it linearly (the default 0.5 gives 10°).
pub const HEAD_PEAK_ANGLE: f64 = 0.35;

/// What planning needs besides the document.
#[derive(Clone)]
pub struct Planner<'a> {
    pub body: &'a Body,
    /// Searched in order; the built-in lexicon comes last.
    pub lexicons: Vec<&'a Lexicon>,
    pub scene: Scene,
    pub speech: &'a dyn SpeechProvider,
    pub voice: VoiceOptions,
    pub dominant: Arm,
    /// Seed of the slight variation of repeated gestures
    /// ([`variation::Variation`]); the same input and seed give the same plan.
    pub seed: u64,
}

/// The outcome of planning a document.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedUtterance {
    /// The schedule, with `performed` cleared for behaviours planning could not realise.
    pub realization: Realization,
    pub plan: MovementPlan,
    /// Warnings of planning (reading warnings are in the document, scheduling ones in the realization).
    pub warnings: Vec<Warning>,
}

fn sync_points(s: &[f64; 7]) -> SyncPoints {
    SyncPoints {
        start: s[0],
        ready: s[1],
        stroke_start: s[2],
        stroke: s[3],
        stroke_end: s[4],
        relax: s[5],
        end: s[6],
    }
}

fn influence(i: Influence) -> GazeInfluence {
    match i {
        Influence::Eyes => GazeInfluence::Eyes,
        Influence::Neck => GazeInfluence::Head,
        Influence::Shoulder => GazeInfluence::Shoulder,
        Influence::Waist => GazeInfluence::Waist,
        Influence::Whole => GazeInfluence::Whole,
    }
}

impl<'a> Planner<'a> {
    /// The built-in lexicon and scene, right-handed, default voice.
    pub fn new(body: &'a Body, speech: &'a dyn SpeechProvider) -> Self {
        Self {
            body,
            lexicons: vec![Lexicon::builtin()],
            scene: Scene::builtin(),
            speech,
            voice: VoiceOptions::default(),
            dominant: Arm::Right,
            seed: 0,
        }
    }

    /// Adds a lexicon, searched before the built-in one and after those added earlier.
    pub fn add_lexicon(&mut self, lexicon: &'a Lexicon) {
        let at = self.lexicons.len().saturating_sub(1);
        self.lexicons.insert(at, lexicon);
    }

    /// Where the eyes are in the rest posture.
    fn eyes(&self) -> Vector3<f64> {
        let frames = self.body.forward(&self.body.rest_pose());
        match self.body.joint_id("skullbase") {
            // About 7 cm in front of and 4 cm above the skull base.
            Some(j) => frames.position[j] + Vector3::new(0.0, 0.04, 0.07),
            None => Vector3::new(0.0, self.body.proportions.eye_height, 0.07),
        }
    }

    /// The gaze target turned by BML's `offsetAngle` towards `offsetDirection`
    /// (LEFT is towards +X, UP towards +Y), about the eyes.
    fn offset_target(&self, g: &GazeSpec, target: Vector3<f64>) -> Vector3<f64> {
        if g.offset_angle_deg == 0.0
            || g.offset_direction.is_empty()
            || g.offset_direction == "POLAR"
        {
            return target;
        }
        let a = g.offset_angle_deg.to_radians();
        let (yaw, pitch) = match g.offset_direction.as_str() {
            "LEFT" => (a, 0.0),
            "RIGHT" => (-a, 0.0),
            "UP" => (0.0, a),
            "DOWN" => (0.0, -a),
            "UPLEFT" => (a, a),
            "UPRIGHT" => (-a, a),
            "DOWNLEFT" => (a, -a),
            "DOWNRIGHT" => (-a, -a),
            _ => (0.0, 0.0),
        };
        let eyes = self.eyes();
        let d = target - eyes;
        // Pitch about the horizontal axis across the line of sight, then yaw about +Y.
        let across = Vector3::y().cross(&d);
        let pitched = if across.norm() > 1e-9 {
            Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(-across), pitch) * d
        } else {
            d
        };
        eyes + Rotation3::from_axis_angle(&Vector3::y_axis(), yaw) * pitched
    }

    /// Schedules `doc` and plans every behaviour that will run.
    pub fn plan(&self, doc: &Document) -> PlannedUtterance {
        let rest = rest_wrists(self.body);
        let timer = TemplateTimer::new(
            self.body,
            self.lexicons.clone(),
            &self.scene,
            rest,
            self.dominant,
        );
        let ctx = SchedulerContext {
            speech: self.speech,
            voice: self.voice.clone(),
            gestures: &timer,
            rest,
            dominant: self.dominant,
        };
        let mut realization = schedule(doc, &ctx);
        let mut plan = MovementPlan::default();
        let mut warnings = Vec::new();
        let utterance_end = realization
            .blocks
            .iter()
            .filter(|b| !b.failed && !b.replaced)
            .flat_map(|b| b.behaviours.iter().map(|s| s.sync[6]))
            .fold(0.0, f64::max);
        // How often each template has been performed so far (for variation).
        let mut performed: std::collections::HashMap<String, u32> = Default::default();
        // Which arms each performed gesture holds when (for template choice).
        let arm_uses: Vec<(String, Hands, f64, f64)> = realization
            .blocks
            .iter()
            .filter(|b| !b.failed && !b.replaced)
            .flat_map(|b| {
                b.behaviours.iter().filter(|s| s.performed).filter_map(|s| {
                    s.hands
                        .map(|h| (format!("{}:{}", b.id, s.id), h, s.sync[0], s.sync[6]))
                })
            })
            .collect();
        for (block, source) in realization.blocks.iter_mut().zip(&doc.blocks) {
            if block.failed || block.replaced {
                continue;
            }
            for sb in block.behaviours.iter_mut().filter(|b| b.performed) {
                let b = &source.behaviours[sb.index];
                let id = format!("{}:{}", block.id, sb.id);
                let mut warn = |kind: WarningType, message: String| {
                    warnings.push(Warning {
                        kind,
                        id: id.clone(),
                        file: doc.file.clone(),
                        pos: Some(b.pos),
                        message,
                    });
                };
                let sync = sync_points(&sb.sync);
                match &b.kind {
                    BehaviourKind::Gesture(_) | BehaviourKind::Pointing(_) => {
                        let hands = sb.hands.unwrap_or(Hands::One(self.dominant));
                        let busy = [Arm::Left, Arm::Right].map(|arm| {
                            arm_uses.iter().any(|(other, h, s, e)| {
                                *other != id && h.uses(arm) && *s < sync.end && sync.start < *e
                            })
                        });
                        let cond = Conditions::at(
                            sync.start,
                            rest,
                            &plan.gestures,
                            busy,
                            behaviour_mode(b) == HandMode::Unspecified,
                        );
                        match timer.instantiate(&id, b, hands, &cond, Timing::Sync(sync)) {
                            Ok((mut inst, choice)) => {
                                let key = format!(
                                    "{}:{}:{}",
                                    choice.template.file,
                                    choice.template.pos.line,
                                    choice.template.id
                                );
                                let n = performed.entry(key).or_insert(0);
                                let variation =
                                    variation::Variation::of(self.seed, &choice.template.id, *n);
                                *n += 1;
                                for g in &mut inst.plan.gestures {
                                    variation.apply(g);
                                }
                                if let Some(why) = &choice.note {
                                    warn(WarningType::CannotCreateBehavior, why.clone());
                                }
                                if let Some(why) = &choice.mismatch {
                                    warn(
                                        WarningType::CannotCreateBehavior,
                                        format!("{why}; performed as the template says"),
                                    );
                                }
                                for w in &inst.warnings {
                                    warn(
                                        WarningType::CannotCreateBehavior,
                                        format!(
                                            "{}:{}:{}: {}",
                                            w.file, w.line, w.column, w.message
                                        ),
                                    );
                                }
                                if let Some(g) = inst.plan.gestures.first() {
                                    sb.hands = match g.limbs {
                                        Limbs::Right => Some(Hands::One(Arm::Right)),
                                        Limbs::Left => Some(Hands::One(Arm::Left)),
                                        Limbs::Both { .. } => Some(Hands::Both),
                                        Limbs::NoArm => sb.hands,
                                    };
                                }
                                plan.gestures.extend(inst.plan.gestures);
                                plan.gazes.extend(inst.plan.gazes);
                            }
                            Err(why) => {
                                sb.performed = false;
                                warn(
                                    WarningType::CannotCreateBehavior,
                                    format!("{why}; not performed"),
                                );
                            }
                        }
                    }
                    BehaviourKind::Head(h) => {
                        let kind = match h.known {
                            Some(HeadLexeme::Nod) => HeadMovementKind::Nod,
                            Some(HeadLexeme::Shake) => HeadMovementKind::Shake,
                            Some(HeadLexeme::Tilt) => HeadMovementKind::Tilt,
                            None => continue,
                        };
                        plan.head_movements.push(PlannedHeadMovement {
                            id,
                            kind,
                            amount: h.amount * HEAD_PEAK_ANGLE,
                            repetitions: h.repetition,
                            sync,
                        });
                    }
                    BehaviourKind::Gaze(g) | BehaviourKind::GazeShift(g) => {
                        let Some(point) = self.scene.resolve(&g.target) else {
                            sb.performed = false;
                            let names = self.scene.names().join(", ");
                            warn(
                                WarningType::NoSuchTarget,
                                format!("target \"{}\" is not in the scene (it names: {names}); the gaze is timed but not performed", g.target),
                            );
                            continue;
                        };
                        let mut sync = sync;
                        if matches!(b.kind, BehaviourKind::GazeShift(_)) {
                            // A lasting shift: the gaze stays until the utterance ends.
                            let hold = utterance_end.max(sync.ready);
                            sync.stroke_end = hold;
                            sync.relax = hold;
                            sync.end = hold;
                        }
                        if g.offset_direction == "POLAR" && g.offset_angle_deg != 0.0 {
                            warn(
                                WarningType::CustomAttributeNotSupported,
                                "offsetDirection POLAR needs a second angle; no offset".into(),
                            );
                        }
                        plan.gazes.push(PlannedGaze {
                            id,
                            target: self.offset_target(g, point),
                            influence: influence(g.influence),
                            sync,
                        });
                    }
                    BehaviourKind::PostureShift(p) => {
                        plan.posture_shifts.push(PlannedPostureShift {
                            id,
                            stance: p.stance.clone(),
                            parts: p.poses.clone(),
                            sync,
                        });
                    }
                    BehaviourKind::Speech(_) | BehaviourKind::Wait | BehaviourKind::Unsupported => {
                    }
                }
            }
        }
        if let Err(e) = plan.validate() {
            warnings.push(Warning {
                kind: WarningType::CannotCreateBehavior,
                id: String::new(),
                file: doc.file.clone(),
                pos: None,
                message: format!("internal: the movement plan is inconsistent: {e}"),
            });
        }
        PlannedUtterance {
            realization,
            plan,
            warnings,
        }
    }
}

#[cfg(test)]
mod tests;
