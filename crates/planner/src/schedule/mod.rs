//! The scheduler: one constraint problem per block over all sync points,
//! solved as a whole.
//!
//! Each block becomes a system of difference constraints over the times of
//! its behaviours' sync points: every sync attribute and `<synchronize>` is
//! an equality, `<before>` / `<after>` orderings, each behaviour's own chain
//! orders its points with the minimum durations the body can achieve
//! ([`timing`]), and no point lies before the block start. The earliest
//! consistent times are longest paths (Bellman–Ford); a positive cycle means
//! the block cannot be met as written, and the cheapest part of that cycle is
//! given up with an IMPOSSIBLE_TO_SCHEDULE warning (never a required one).
//! Then preferred durations are met as far as the constraints allow, strokes
//! first, holds last, and every point takes its earliest consistent time.
//!
//! Arms are chosen between a first, provisional solution and the final one
//! ([`hands`]), so that preparation times start from where each hand really
//! is and a gesture that closely follows another on the same arm takes over
//! its retraction (co-articulation).

mod block;
mod describe;
pub mod difference;
mod earlier;
pub mod gesture_timing;
pub mod hands;
mod spoken;
pub mod timing;

use gestus_body::Body;
use gestus_speech::{Estimator, SpeechProvider, SpeechTiming, VoiceOptions};

use crate::bml::{Composition, Document, SyncName};
use crate::diagnostics::Warning;
pub use gesture_timing::{DefaultGestureTimer, GestureTimer, GestureTiming};
pub use hands::{Arm, HandOptions, Hands, PerArm};
pub use spoken::{SpeechAudioError, SpokenSpeech};

/// What the scheduler consults besides the document.
pub struct SchedulerContext<'a> {
    pub speech: &'a dyn SpeechProvider,
    pub voice: VoiceOptions,
    pub gestures: &'a dyn GestureTimer,
    /// Wrist positions of the rest posture, where every arm starts.
    pub rest: PerArm,
    /// The agent's dominant hand.
    pub dominant: Arm,
}

/// The built-in speech estimator and gesture timing for `body`, right-handed.
pub struct DefaultTimers {
    pub estimator: Estimator,
    pub gestures: DefaultGestureTimer,
    pub rest: PerArm,
}

impl DefaultTimers {
    pub fn new(body: &Body) -> Self {
        Self {
            estimator: Estimator::default(),
            gestures: DefaultGestureTimer::new(body),
            rest: gesture_timing::rest_wrists(body),
        }
    }

    pub fn context(&self) -> SchedulerContext<'_> {
        SchedulerContext {
            speech: &self.estimator,
            voice: VoiceOptions::default(),
            gestures: &self.gestures,
            rest: self.rest,
            dominant: Arm::Right,
        }
    }
}

/// One behaviour with its times (seconds from the start of the utterance).
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduledBehaviour {
    pub id: String,
    /// The BML element (`gesture`, `speech` …).
    pub element: String,
    /// Index into the block's `behaviours` in the [`Document`].
    pub index: usize,
    /// start, ready, strokeStart, stroke, strokeEnd, relax, end.
    pub sync: [f64; 7],
    /// Speech `<sync>` points.
    pub text_syncs: Vec<(String, f64)>,
    /// Strokes of repetitions 2, 3 … of a head movement.
    pub stroke_repeats: Vec<f64>,
    /// The arms of a gesture or pointing.
    pub hands: Option<Hands>,
    /// The gesture this one flows into without returning to rest.
    pub coarticulates_into: Option<String>,
    /// The gesture this one follows without a rest in between.
    pub coarticulated_from: Option<String>,
    /// Word and sync times of a speech, relative to its start.
    pub speech: Option<SpeechTiming>,
    /// The provider that timed the speech (`espeak-ng`, `estimator`); the
    /// estimator when the one asked for failed and it stood in.
    pub speech_provider: Option<String>,
    /// False for behaviours that only take part in the timing (unsupported
    /// elements, unknown head lexemes): they do not move the body.
    pub performed: bool,
}

impl ScheduledBehaviour {
    pub fn time(&self, sync: SyncName) -> f64 {
        self.sync[sync.index()]
    }
}

/// One block after scheduling.
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduledBlock {
    pub id: String,
    pub composition: Composition,
    /// When the block starts (absolute).
    pub start: f64,
    /// When its last performed behaviour ends (`start` when none does).
    pub end: f64,
    /// Behaviours that will run, in document order.
    pub behaviours: Vec<ScheduledBehaviour>,
    /// The block's required constraints cannot be met: nothing of it runs.
    pub failed: bool,
    /// A later REPLACE block removed this one before it started.
    pub replaced: bool,
}

impl ScheduledBlock {
    pub fn behaviour(&self, id: &str) -> Option<&ScheduledBehaviour> {
        self.behaviours.iter().find(|b| b.id == id)
    }
}

/// The schedule of a whole document.
#[derive(Debug, Clone, PartialEq)]
pub struct Realization {
    pub blocks: Vec<ScheduledBlock>,
    /// Warnings of scheduling (the reader's are in the [`Document`]).
    pub warnings: Vec<Warning>,
}

impl Realization {
    pub fn block(&self, id: &str) -> Option<&ScheduledBlock> {
        self.blocks.iter().find(|b| b.id == id)
    }
}

/// Schedules every block of `doc` in order. MERGE blocks start when they
/// arrive (all blocks of a document arrive together, at 0), APPEND blocks when
/// everything before them has ended, REPLACE blocks at 0 after removing
/// everything before them.
pub fn schedule(doc: &Document, ctx: &SchedulerContext) -> Realization {
    let mut earlier = earlier::Earlier::default();
    let mut warnings = Vec::new();
    for block in &doc.blocks {
        let start = match block.composition {
            Composition::Merge => 0.0,
            Composition::Append => earlier.end(),
            Composition::Replace => {
                earlier.replace_all();
                0.0
            }
        };
        earlier.prepare_for(block);
        let scheduled =
            block::schedule_block(&doc.file, block, start, &earlier, ctx, &mut warnings);
        earlier.push(scheduled);
    }
    Realization {
        blocks: earlier.into_blocks(),
        warnings,
    }
}

#[cfg(test)]
mod tests;
