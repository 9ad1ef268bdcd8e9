//! What the viewer shows beside the motion, carried in the `.glb` itself
//! (document `extras.gestus`), so `gestus view FILE.glb` has it without the
//! realizer: the warnings, the words and sync points of the speech (from
//! the clip's speech track), and the gesture strokes.

use gestus_clip::{Clip, SpeechTrack};
use serde_json::{json, Value};

/// One warning as the viewer lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct NoteWarning {
    /// The BML warning type, e.g. `TIMING_CONFLICT`.
    pub kind: String,
    /// `block:behaviour`.
    pub id: String,
    /// `file:line:column: message`.
    pub description: String,
}

/// A gesture's stroke phase, seconds on the clip's time axis.
#[derive(Debug, Clone, PartialEq)]
pub struct NoteStroke {
    pub id: String,
    pub start: f64,
    pub end: f64,
}

/// The notes of one clip.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ViewerNotes {
    pub warnings: Vec<NoteWarning>,
    pub strokes: Vec<NoteStroke>,
}

impl ViewerNotes {
    /// `{"warnings": [...], "strokes": [...], "words": [...], "syncs": [...]}`
    /// (what goes under `extras.gestus`).
    pub fn to_json(&self, clip: &Clip) -> Value {
        self.to_json_with(clip.speech.as_ref())
    }

    /// [`ViewerNotes::to_json`] for a clip with this speech track, for a
    /// clip written as it was rendered (never whole in memory).
    pub fn to_json_with(&self, speech: Option<&SpeechTrack>) -> Value {
        let warnings: Vec<Value> = self
            .warnings
            .iter()
            .map(|w| json!({"type": w.kind, "id": w.id, "description": w.description}))
            .collect();
        let strokes: Vec<Value> = self
            .strokes
            .iter()
            .map(|s| json!({"id": s.id, "start": s.start, "end": s.end}))
            .collect();
        let mut words = Vec::new();
        let mut syncs = Vec::new();
        for speech in speech.iter().flat_map(|t| &t.speeches) {
            for w in &speech.words {
                words.push(json!({"text": w.text, "start": w.start, "end": w.end}));
            }
            for s in &speech.syncs {
                syncs.push(json!({"id": format!("{}:{}", speech.id, s.id), "time": s.time}));
            }
        }
        json!({"warnings": warnings, "strokes": strokes, "words": words, "syncs": syncs})
    }
}
