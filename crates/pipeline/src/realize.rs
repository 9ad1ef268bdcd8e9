//! The stages in order: read the text (BML 1.0, or a MURML utterance),
//! schedule and plan it, form the motor programs, render the clip, attach
//! the speech track, mix the speech audio and write the BML feedback.

use gestus_body::Body;
use gestus_clip::{Clip, SpeechTrack};
use gestus_gestuary::{Bindings, GestuaryError, Lexicon, MurmlDocument};
use gestus_motor::{plan_programs, AnimationQueue, MotorPlanSettings};
use gestus_plan::MovementPlan;
use gestus_planner::bml::{read_bml, Document};
use gestus_planner::feedback::{plan_prediction, warning_element, write_feedback};
use gestus_planner::limits::Limits;
use gestus_planner::planning::{cover_motor_spans, retime_plan, PlannedUtterance, Planner, Scene};
use gestus_planner::schedule::{Realization as Schedule, SpeechAudioError};
use gestus_planner::{BmlError, SourcePos, Warning};
use gestus_speech::{Audio, SpeechProvider};

use crate::durations::{retimed_warning, MotorModel};
use crate::prediction::{predicted_behaviours, PredictedBehaviour};
use crate::refusal::{Problem, ReadError, Refusal};
use crate::speech;
use crate::stream::{render_into, ClipCollector, FrameSink, RenderFailure, Rendered};
use crate::times_only::TimesOnly;
use crate::warnings::{motor_warning, murml_warning};

/// Whether to mix the utterance's speech audio.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AudioWanted {
    /// No audio.
    None,
    /// The audio when every speech has sound (a synthesizing provider);
    /// none when there is no speech or some speech was only timed.
    #[default]
    IfSpoken,
    /// The audio, always (silence for an utterance without speech); a
    /// provider without sound, or a speech timed without it, is a refusal.
    Required,
}

/// The whole chain from text to animation, rendered in memory.
///
/// ```no_run
/// use gestus_pipeline::Pipeline;
/// # fn demo(text: &str) -> Result<(), gestus_pipeline::Refusal> {
/// let body = gestus_body::Body::default();
/// let speech = gestus_speech::Estimator::default();
/// let realized = Pipeline::new(&body, &speech).realize("talk.xml", text)?;
/// for w in &realized.warnings {
///     eprintln!("{w}"); // KIND [block:behaviour] talk.xml:LINE:COLUMN: message
/// }
/// let clip = realized.clip.expect("motion is on by default"); // with its speech track
/// println!("{} frames, feedback {} bytes", clip.len(), realized.feedback.len());
/// # Ok(()) }
/// ```
pub struct Pipeline<'a> {
    /// Body, lexicons, scene, speech provider and the default voice of
    /// every `<speech>`.
    pub planner: Planner<'a>,
    /// Frames per second of the clip.
    pub fps: f64,
    /// Whether to render the clip. Without it the text is only read,
    /// scheduled and planned: feedback and warnings, no motor warnings.
    pub motion: bool,
    /// Whether to mix the speech audio; with [`AudioWanted::None`] no
    /// speech's audio is kept at all.
    pub audio: AudioWanted,
    /// Every speech must be timed by the planner's provider itself; a speech
    /// that fell back to the estimator (its own voice unknown to the
    /// engine) is a refusal instead of a warning.
    pub strict_speech: bool,
    /// Caps on behaviours, sync points, timeline length and frames; a text
    /// over one is a [`Problem::Limit`] refusal, before anything is
    /// allocated for it.
    pub limits: Limits,
}

/// What a text became.
#[derive(Debug, Clone)]
pub struct Realization {
    pub utterance: Utterance,
    /// The animation (with its speech track), when motion was asked for.
    /// It lasts until the last movement or the last speech ends, whichever
    /// is later, so the speech audio fits it.
    pub clip: Option<Clip>,
    /// The BML 1.0 feedback document (XML): prediction and warnings.
    pub feedback: String,
    /// Every warning in stage order (reading, scheduling, planning, motor),
    /// each with file, line and column where it has a place.
    pub warnings: Vec<Warning>,
    /// The speech of the whole utterance on the clip's time axis (first
    /// sample at time 0), as long as the clip; see [`AudioWanted`].
    pub audio: Option<Audio>,
}

/// The text as read and planned.
#[derive(Debug, Clone)]
pub enum Utterance {
    Bml {
        doc: Document,
        planned: PlannedUtterance,
    },
    /// A MURML utterance: gestures with their own timing, no speech.
    Murml { plan: MovementPlan },
}

/// A BML text planned down to motor programs, not rendered: what a live
/// timeline merges.
pub struct PlannedBml {
    pub doc: Document,
    pub planned: PlannedUtterance,
    /// The motor programs, times from the text's start.
    pub queue: AnimationQueue,
    /// Reading, scheduling, planning and motor planning warnings.
    pub warnings: Vec<Warning>,
}

impl Realization {
    /// The movement plan that was animated.
    pub fn plan(&self) -> &MovementPlan {
        match &self.utterance {
            Utterance::Bml { planned, .. } => &planned.plan,
            Utterance::Murml { plan } => plan,
        }
    }

    /// The schedule of a BML text (blocks, behaviours, speeches).
    pub fn schedule(&self) -> Option<&Schedule> {
        match &self.utterance {
            Utterance::Bml { planned, .. } => Some(&planned.realization),
            Utterance::Murml { .. } => None,
        }
    }

    /// The predicted sync times of every behaviour that runs, as in the
    /// feedback's `<predictionFeedback>`; empty for a MURML utterance.
    pub fn prediction(&self) -> Vec<PredictedBehaviour> {
        self.schedule().map_or_else(Vec::new, predicted_behaviours)
    }

    /// One line for people: what was planned.
    pub fn describe(&self) -> String {
        let plan = self.plan();
        match &self.utterance {
            Utterance::Bml { planned, .. } => {
                let blocks = &planned.realization.blocks;
                let performed: usize = blocks
                    .iter()
                    .map(|b| b.behaviours.iter().filter(|s| s.performed).count())
                    .sum();
                format!(
                    "planned {} block(s), {performed} behaviour(s): {} gesture(s), {} head movement(s), {} gaze(s), {} posture shift(s)",
                    blocks.len(),
                    plan.gestures.len(),
                    plan.head_movements.len(),
                    plan.gazes.len(),
                    plan.posture_shifts.len()
                )
            }
            Utterance::Murml { .. } => format!(
                "planned a MURML utterance: {} gesture(s)",
                plan.gestures.len()
            ),
        }
    }

    /// Which provider timed how many speeches; `None` without speech.
    pub fn speech_summary(&self) -> Option<String> {
        self.schedule().and_then(speech::summary)
    }

    /// The audio as a WAV file (mono 16-bit PCM), when there is audio.
    pub fn wav(&self) -> Option<Result<Vec<u8>, String>> {
        self.audio
            .as_ref()
            .map(|a| gestus_speech::wav_bytes(a).map_err(|e| e.to_string()))
    }
}

/// The block id of a MURML utterance's prediction (it has no `<bml id>`).
pub const MURML_BLOCK: &str = "murml";

/// Only a document that is well-formed XML but not BML may be MURML.
fn may_be_murml(e: &BmlError) -> bool {
    e.message.starts_with("expected a BML 1.0 <bml> block")
}

impl<'a> Pipeline<'a> {
    /// The built-in lexicon and scene, the default voice, the default frame
    /// rate, motion on, audio when the speech has sound.
    pub fn new(body: &'a Body, speech: &'a dyn SpeechProvider) -> Pipeline<'a> {
        Pipeline {
            planner: Planner::new(body, speech),
            fps: gestus_clip::DEFAULT_FPS,
            motion: true,
            audio: AudioWanted::default(),
            strict_speech: false,
            limits: Limits::default(),
        }
    }

    /// Adds lexicons, searched in order before the built-in one.
    pub fn with_lexicons(mut self, lexicons: impl IntoIterator<Item = &'a Lexicon>) -> Self {
        for lexicon in lexicons {
            self.planner.add_lexicon(lexicon);
        }
        self
    }

    pub fn with_scene(mut self, scene: Scene) -> Self {
        self.planner.scene = scene;
        self
    }

    /// Realizes `text`, BML 1.0 or a MURML utterance (told apart by the root
    /// element); `name` stands for the file in messages. Nothing is written.
    pub fn realize(&self, name: &str, text: &str) -> Result<Realization, Refusal> {
        let mut collector = ClipCollector::default();
        let (mut realization, _) = self.realize_with(name, text, &mut collector)?;
        realization.clip = collector.into_clip();
        Ok(realization)
    }

    /// [`Pipeline::realize`] with the frames going to `sink` (the
    /// realization's `clip` is `None`).
    pub(crate) fn realize_with(
        &self,
        name: &str,
        text: &str,
        sink: &mut dyn FrameSink,
    ) -> Result<(Realization, Option<Rendered>), Refusal> {
        if self.audio == AudioWanted::Required && self.planner.speech.audio_sample_rate().is_none()
        {
            return Err(Refusal::new(
                Problem::Soundless {
                    provider: self.planner.speech.name().to_string(),
                },
                Vec::new(),
            ));
        }
        match read_bml(name, text) {
            Ok(doc) => self.realize_bml(name, doc, sink),
            Err(e) if may_be_murml(&e) => self.realize_murml(name, text, &e, sink),
            Err(e) => Err(Refusal::new(Problem::Unreadable(e.into()), Vec::new())),
        }
    }

    /// Reads and plans a BML text and forms its motor programs, without
    /// rendering them (times from the text's start).
    pub fn plan_bml(&self, name: &str, text: &str) -> Result<PlannedBml, Refusal> {
        let doc = read_bml(name, text)
            .map_err(|e| Refusal::new(Problem::Unreadable(e.into()), Vec::new()))?;
        let limit = |e, warnings: &[Warning]| Refusal::new(Problem::Limit(e), warnings.to_vec());
        self.limits
            .check_document(&doc)
            .map_err(|e| limit(e, &doc.warnings))?;
        let planned = self.planner.plan(&doc);
        let mut warnings = planning_warnings(&doc, &planned);
        self.limits
            .check_schedule(&doc, &planned.realization)
            .and_then(|()| self.limits.check_duration(name, planned.plan.end_time()))
            .map_err(|e| limit(e, &warnings))?;
        let (queue, motor) = plan_programs(
            &planned.plan,
            self.planner.body,
            &MotorPlanSettings::default(),
        )
        .map_err(|e| Refusal::new(motor_problem(name, e), warnings.clone()))?;
        warnings.extend(motor.iter().map(|w| motor_warning(w, name, Some(&doc))));
        Ok(PlannedBml {
            doc,
            planned,
            queue,
            warnings,
        })
    }

    fn realize_bml(
        &self,
        name: &str,
        doc: Document,
        sink: &mut dyn FrameSink,
    ) -> Result<(Realization, Option<Rendered>), Refusal> {
        if let Err(e) = self.limits.check_document(&doc) {
            return Err(Refusal::new(Problem::Limit(e), doc.warnings));
        }
        // Without audio wanted, each speech's samples are dropped as soon as
        // it is timed instead of being kept with the schedule.
        let times_only = TimesOnly(self.planner.speech);
        let planned = if self.audio == AudioWanted::None {
            Planner {
                speech: &times_only,
                ..self.planner.clone()
            }
            .plan(&doc)
        } else {
            self.planner.plan(&doc)
        };
        let mut warnings = planning_warnings(&doc, &planned);
        let schedule = &planned.realization;
        if let Err(e) = self.limits.check_schedule(&doc, schedule) {
            return Err(Refusal::new(Problem::Limit(e), warnings));
        }
        if self.strict_speech {
            let provider = self.planner.speech.name();
            let others = speech::not_spoken_by(schedule, provider);
            if !others.is_empty() {
                return Err(Refusal::new(
                    Problem::NotSpokenBy {
                        provider: provider.to_string(),
                        speeches: others,
                    },
                    warnings,
                ));
            }
        }
        let mut extra = planned.warnings.clone();
        let track = speech::track(schedule);
        let rendered = match self.animate(
            name,
            &planned.plan,
            schedule,
            Some(&doc),
            track.as_ref(),
            sink,
        ) {
            Ok(Some((rendered, motor))) => {
                extra.extend(motor.iter().cloned());
                warnings.extend(motor);
                Some(rendered)
            }
            Ok(None) => None,
            Err(problem) => return Err(Refusal::new(problem, warnings)),
        };
        let length = rendered.as_ref().map_or_else(
            || planned.plan.end_time().max(schedule.speech_end()),
            |r| r.duration(),
        );
        let audio = match self.audio(schedule, length) {
            Ok(a) => a,
            Err(problem) => return Err(Refusal::new(problem, warnings)),
        };
        let feedback = write_feedback(&doc, schedule, &extra);
        let realization = Realization {
            utterance: Utterance::Bml { doc, planned },
            clip: None,
            feedback,
            warnings,
            audio,
        };
        Ok((realization, rendered))
    }

    fn realize_murml(
        &self,
        name: &str,
        text: &str,
        bml_error: &BmlError,
        sink: &mut dyn FrameSink,
    ) -> Result<(Realization, Option<Rendered>), Refusal> {
        // The position is the MURML reader's: the text is well-formed XML
        // that is not BML, so what stopped it is in its MURML.
        let unreadable = |message: String, pos: Option<SourcePos>| {
            let e = ReadError {
                message,
                file: name.to_string(),
                pos,
            };
            Refusal::new(Problem::Unreadable(e), Vec::new())
        };
        let at = |e: &GestuaryError| Some(SourcePos::new(e.line, e.column));
        // A document with a MURML root is MURML and its error is MURML's
        // alone; only one that is neither is told what both readers expected.
        let parsed = gestus_gestuary::read_str(name, text).map_err(|e| {
            let message = if e.message.starts_with("unexpected root element") {
                format!("{bml_error}; read as MURML: {e}")
            } else {
                e.to_string()
            };
            unreadable(message, at(&e))
        })?;
        let MurmlDocument::Utterance(gestures) = &parsed.value else {
            return Err(unreadable(format!(
                "{name}: a MURML lexicon or description, not an utterance; expected a BML document or a MURML utterance"
            ), None));
        };
        let mut instance =
            gestus_gestuary::instantiate_utterance(gestures, self.planner.body, &Bindings::new())
                .map_err(|e| unreadable(e.to_string(), at(&e)))?;
        let mut warnings: Vec<Warning> = parsed
            .warnings
            .iter()
            .chain(&instance.warnings)
            .map(murml_warning)
            .collect();
        // The utterance's own timing, re-timed where it asks for a movement
        // faster than the body can make (before the times are predicted).
        let model = MotorModel {
            body: self.planner.body,
            settings: MotorPlanSettings::default(),
        };
        for r in retime_plan(&mut instance.plan, &model) {
            let id = format!("{MURML_BLOCK}:{}", r.behaviour);
            warnings.push(retimed_warning(&r, name, id));
        }
        // Each behaviour predicted from when the body starts moving for it
        // to when it stops (a long preparation, a gaze's return).
        cover_motor_spans(&mut instance.plan, &model);
        // A MURML utterance has no speech.
        let no_speech = Schedule {
            blocks: Vec::new(),
            warnings: Vec::new(),
        };
        let rendered = match self.animate(name, &instance.plan, &no_speech, None, None, sink) {
            Ok(Some((rendered, motor))) => {
                warnings.extend(motor);
                Some(rendered)
            }
            Ok(None) => None,
            Err(problem) => return Err(Refusal::new(problem, warnings)),
        };
        let length = rendered
            .as_ref()
            .map_or_else(|| instance.plan.end_time(), |r| r.duration());
        let audio = match self.audio(&no_speech, length) {
            Ok(a) => a,
            Err(problem) => return Err(Refusal::new(problem, warnings)),
        };
        let mut feedback = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<feedback>\n");
        for w in &warnings {
            feedback.push_str(&warning_element(w));
            feedback.push('\n');
        }
        feedback.push_str(&plan_prediction(MURML_BLOCK, &instance.plan));
        feedback.push_str("</feedback>\n");
        let realization = Realization {
            utterance: Utterance::Murml {
                plan: instance.plan,
            },
            clip: None,
            feedback,
            warnings,
            audio,
        };
        Ok((realization, rendered))
    }

    /// Renders the plan into `sink` when motion is asked for, until the
    /// last movement or the last speech ends; the motor warnings placed in
    /// `doc`.
    fn animate(
        &self,
        name: &str,
        plan: &MovementPlan,
        schedule: &Schedule,
        doc: Option<&Document>,
        track: Option<&SpeechTrack>,
        sink: &mut dyn FrameSink,
    ) -> Result<Option<(Rendered, Vec<Warning>)>, Problem> {
        if !self.motion {
            return Ok(None);
        }
        let until = plan.end_time().max(schedule.speech_end());
        self.limits
            .check_duration(name, until)
            .and_then(|()| self.limits.check_frames(name, until, self.fps))
            .map_err(Problem::Limit)?;
        let failure = |e| motor_problem(name, e);
        let (queue, mut motor) =
            plan_programs(plan, self.planner.body, &MotorPlanSettings::default())
                .map_err(failure)?;
        // The motor stage may append returns to rest after the plan's end.
        let rendered = until.max(queue.end_time());
        self.limits
            .check_duration(name, rendered)
            .and_then(|()| self.limits.check_frames(name, rendered, self.fps))
            .map_err(Problem::Limit)?;
        let (rendered, more) =
            render_into(&queue, self.fps, until, track, sink).map_err(|e| match e {
                RenderFailure::Motor(e) => render_problem(name, e, plan, doc),
                RenderFailure::Sink(message) => Problem::Output(message),
            })?;
        motor.extend(more);
        let warnings = motor.iter().map(|w| motor_warning(w, name, doc)).collect();
        Ok(Some((rendered, warnings)))
    }

    /// The utterance's audio, `length` seconds from time zero.
    fn audio(&self, schedule: &Schedule, length: f64) -> Result<Option<Audio>, Problem> {
        let wanted = match self.audio {
            AudioWanted::None => false,
            AudioWanted::IfSpoken => speech::all_spoken_aloud(schedule),
            AudioWanted::Required => true,
        };
        if !wanted {
            return Ok(None);
        }
        let speech = self.planner.speech;
        let Some(rate) = speech::audio_rate(schedule, speech) else {
            return Err(Problem::Soundless {
                provider: speech.name().to_string(),
            });
        };
        match schedule.speech_audio(rate, length) {
            Ok(audio) => Ok(Some(audio)),
            Err(e @ SpeechAudioError::NoAudio(_)) => Err(Problem::NoAudio(e.to_string())),
            Err(e @ SpeechAudioError::Mix(_)) => Err(Problem::Audio(e.to_string())),
        }
    }
}

fn motor_problem(name: &str, e: gestus_motor::MotorError) -> Problem {
    Problem::Motor {
        file: name.to_string(),
        message: e.to_string(),
    }
}

/// A refusal of the motor stage that the text caused (the plan asks for
/// more than it renders) is the text's error, at the behaviour that ends
/// last; one of the body or the program is the motor stage's.
fn render_problem(
    name: &str,
    e: gestus_motor::MotorError,
    plan: &MovementPlan,
    doc: Option<&Document>,
) -> Problem {
    let gestus_motor::MotorError::Plan(message) = &e else {
        return motor_problem(name, e);
    };
    let latest = plan
        .gestures
        .iter()
        .map(|g| (g.sync.end, g.id.as_str()))
        .chain(
            plan.head_movements
                .iter()
                .map(|h| (h.sync.end, h.id.as_str())),
        )
        .chain(plan.gazes.iter().map(|g| (g.sync.end, g.id.as_str())))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let pos = latest.and_then(|(_, id)| {
        let (block, behaviour) = id.split_once(':')?;
        let block = doc?.blocks.iter().find(|b| b.id == block)?;
        Some(block.behaviour(behaviour)?.pos)
    });
    let by = latest.map_or_else(String::new, |(end, id)| {
        format!(" ({id} ends at {end:.3} s)")
    });
    Problem::Unanimatable {
        file: name.to_string(),
        pos,
        message: format!("{message}{by}"),
    }
}

/// Reading, scheduling and planning warnings, in that order.
fn planning_warnings(doc: &Document, planned: &PlannedUtterance) -> Vec<Warning> {
    doc.warnings
        .iter()
        .chain(&planned.realization.warnings)
        .chain(&planned.warnings)
        .cloned()
        .collect()
}
