//! Each behaviour's timing model: speech from the speech provider, arms
//! from the gesture timer and where the hand comes from.

use std::collections::HashMap;

use gestus_speech::synthesize_or_estimate;

use super::{speech_request, Plan};
use crate::bml::{Behaviour, BehaviourKind};
use crate::diagnostics::WarningType;
use crate::schedule::hands::{HandOptions, Hands};
use crate::schedule::timing::{fitts_time, BehaviourModel, Durations, HAND_FORMING};

impl Plan<'_> {
    /// The model before arms are chosen: arms as their mode says (else the
    /// dominant one), preparing from rest.
    pub(super) fn initial_model(&mut self, i: usize, b: &Behaviour) -> BehaviourModel {
        match &b.kind {
            BehaviourKind::Gesture(_) | BehaviourKind::Pointing(_) => {
                if let Err((kind, why)) = self.ctx.gestures.performable(b) {
                    self.performed[i] = false;
                    let id = self.behaviour_warning_id(i);
                    self.warn(
                        kind,
                        id,
                        b.pos,
                        format!(
                            "{why}; it is timed so that references to it hold, but not performed"
                        ),
                    );
                }
                let hands = match self.ctx.gestures.hand_options(b) {
                    HandOptions::Fixed(h) => h,
                    HandOptions::Either { prefer } => {
                        Hands::One(prefer.unwrap_or(self.ctx.dominant))
                    }
                };
                self.hands[i] = Some(hands);
                self.arm_model(i, hands)
            }
            BehaviourKind::Speech(spec) => {
                let request = speech_request(spec);
                let mut voice = self.ctx.voice.clone();
                // A speech that names its language but no voice speaks that
                // language's voice, not the caller's voice for another one.
                let own = |names: &[&str]| {
                    spec.options.iter().any(|o| {
                        gestus_speech::is_speech_option(o.namespace.as_deref(), &o.name)
                            && names.contains(&o.name.as_str())
                    })
                };
                if own(&["lang", "language"]) && !own(&["voice"]) {
                    voice.voice = None;
                }
                for o in &spec.options {
                    // Checked when read; a value that fails now leaves the voice as it was.
                    let _ = gestus_speech::apply_speech_attribute(
                        &mut voice,
                        o.namespace.as_deref(),
                        &o.name,
                        &o.value,
                    );
                }
                let id = self.behaviour_warning_id(i);
                let timing = match synthesize_or_estimate(self.ctx.speech, &request, &voice) {
                    Ok(spoken) => {
                        if let Some(why) = spoken.warning {
                            self.warn(WarningType::CannotCreateBehavior, id, b.pos, why);
                        }
                        self.speech_provider[i] = Some(spoken.provider);
                        Some(spoken.timing)
                    }
                    Err(err) => {
                        self.warn(
                            WarningType::CannotCreateBehavior,
                            id,
                            b.pos,
                            format!("speech cannot be timed: {err}; left out"),
                        );
                        None
                    }
                };
                match timing {
                    Some(t) => {
                        // By id, the first of each (a speech may have thousands).
                        let times: HashMap<&str, f64> = t
                            .syncs
                            .iter()
                            .rev()
                            .map(|s| (s.id.as_str(), s.time))
                            .collect();
                        let syncs = spec
                            .sync_ids()
                            .map(|id| (id.to_string(), times.get(id).copied().unwrap_or(0.0)));
                        let model = BehaviourModel::speech(t.duration, syncs);
                        self.speech[i] = Some(t);
                        model
                    }
                    None => {
                        self.live[i] = false;
                        BehaviourModel::wait()
                    }
                }
            }
            BehaviourKind::Head(spec) => {
                if spec.known.is_none() {
                    self.performed[i] = false;
                    let id = self.behaviour_warning_id(i);
                    self.warn(
                        WarningType::CannotCreateBehavior,
                        id,
                        b.pos,
                        format!(
                            "head lexeme \"{}\" is not NOD, SHAKE or TILT; it is timed like a nod so that references to it hold, but the head does not move",
                            spec.lexeme
                        ),
                    );
                }
                BehaviourModel::head(spec)
            }
            BehaviourKind::Gaze(g) => BehaviourModel::gaze(g.influence),
            BehaviourKind::GazeShift(g) => BehaviourModel::gaze_shift(g.influence),
            BehaviourKind::PostureShift(_) => BehaviourModel::posture_shift(),
            BehaviourKind::Wait => BehaviourModel::wait(),
            BehaviourKind::Unsupported => {
                self.performed[i] = false;
                BehaviourModel::wait()
            }
        }
    }

    /// Preparation from where the arm is (rest, or the end of the gesture it
    /// follows), no shorter than the hand's forming, the template's stroke, and a retraction to rest unless the
    /// gesture flows into the next one.
    pub(super) fn arm_model(&self, i: usize, hands: Hands) -> BehaviourModel {
        let b = &self.block.behaviours[i];
        let timing = self.ctx.gestures.timing(b, hands);
        let from = self.coart_from[i].map(|a| {
            let before = &self.block.behaviours[a];
            self.ctx
                .gestures
                .timing(before, self.hands[a].unwrap_or(hands))
                .stroke_end
        });
        let mut prep_amplitude: f64 = 0.0;
        let mut back_amplitude: f64 = 0.0;
        for arm in hands.arms() {
            let k = arm.index();
            let here = from.map_or(self.ctx.rest[k], |ends| ends[k]);
            prep_amplitude = prep_amplitude.max((timing.stroke_start[k] - here).norm());
            back_amplitude = back_amplitude.max((timing.stroke_end[k] - self.ctx.rest[k]).norm());
        }
        let prep = fitts_time(prep_amplitude).max(HAND_FORMING);
        // A retraction may be cut short: the hand is released at `end` and
        // the rest of the way back is appended after it (§4.2).
        let retraction = if self.coart_into[i].is_some() {
            Durations::ZERO
        } else {
            Durations::new(0.0, fitts_time(back_amplitude))
        };
        BehaviourModel::arm(
            Durations::exactly(prep),
            timing.stroke,
            timing.stroke_peak,
            retraction,
        )
    }
}
