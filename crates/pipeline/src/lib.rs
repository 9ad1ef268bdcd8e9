//! gestus-pipeline: the stages of gestus run in order, in memory.
//!
//! BML 1.0 (or a MURML utterance) → planner (schedule, templates, limb
//! choice, binding) → motor programs → clip, with the speech track on the
//! clip, the BML feedback document, every warning with file, line and
//! column, and the utterance's speech audio. Nothing is written: the
//! `gestus realize` command writes the outputs, the live server serves them.
//!
//! ```no_run
//! use gestus_pipeline::{choose_provider, AudioWanted, Pipeline};
//! use gestus_speech::{ProviderChoice, VoiceOptions};
//! # fn demo(text: &str) -> Result<(), Box<dyn std::error::Error>> {
//! let body = gestus_body::Body::default();
//! let voice = VoiceOptions::default();
//! let chosen = choose_provider(ProviderChoice::Auto, &voice)?; // eSpeak NG when present
//! for why in &chosen.fallbacks {
//!     eprintln!("warning: {why}; speech times come from the built-in estimator");
//! }
//! let mut pipeline = Pipeline::new(&body, chosen.provider.as_ref());
//! pipeline.planner.voice = voice;
//! pipeline.fps = 60.0;
//! pipeline.audio = AudioWanted::IfSpoken;
//! let realized = pipeline.realize("talk.xml", text)?;
//! let clip = realized.clip.as_ref().expect("motion is on"); // clip.speech: words, syncs
//! let wav: Option<Vec<u8>> = realized.wav().transpose()?;   // same time zero as the clip
//! # let _ = (clip, wav); Ok(()) }
//! ```

mod durations;
pub mod live;
mod prediction;
mod realize;
mod refusal;
pub mod speech;
mod stream;
mod times_only;
mod warnings;

pub use durations::MotorModel;
pub use live::{LiveEvent, LiveSession};
pub use prediction::{predicted_behaviours, PredictedBehaviour};
pub use realize::{AudioWanted, Pipeline, PlannedBml, Realization, Utterance};
pub use refusal::{Problem, ReadError, Refusal};
pub use speech::{choose_provider, ChosenSpeech, SpeechProblem, VoiceOption};
pub use stream::{ClipCollector, FrameSink, Rendered, Streamed};
pub use warnings::{motor_warning, murml_warning};
