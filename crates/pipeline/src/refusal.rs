//! Why a text could not be realized, with the warnings found before.

use gestus_planner::limits::LimitExceeded;
use gestus_planner::{BmlError, SourcePos, Warning};

/// What stopped a realization.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    /// The text cannot be read (malformed XML, neither BML nor a MURML
    /// utterance, a MURML error); the message names file, line and column.
    #[error("{0}")]
    Unreadable(ReadError),
    /// [`crate::Pipeline::strict_speech`]: these speeches (`id (provider)`)
    /// were not timed by the chosen provider; the warnings say why.
    #[error("not spoken by {provider}: {}", .speeches.join(", "))]
    NotSpokenBy {
        provider: String,
        speeches: Vec<String>,
    },
    /// Audio was required but the provider makes no sound.
    #[error("speech is timed by the built-in {provider}, which makes no sound")]
    Soundless { provider: String },
    /// Audio was required but some speeches have none (they fell back to
    /// the estimator); the message names them.
    #[error("{0}")]
    NoAudio(String),
    /// The motor stage could not animate the plan.
    #[error("{file}: the motor stage cannot animate the plan: {message}")]
    Motor { file: String, message: String },
    /// The text asks for what the motor stage refuses to render (a clip
    /// longer than it renders, from a time far in the future): an input
    /// error, placed at the behaviour that asks for it when one does.
    #[error("{}: {message}", located(.file, .pos))]
    Unanimatable {
        file: String,
        pos: Option<SourcePos>,
        message: String,
    },
    /// The speech audio could not be mixed.
    #[error("{0}")]
    Audio(String),
    /// The text asks for more than a cap allows (behaviours, sync points,
    /// timeline length, frames: [`crate::Pipeline::limits`]); the message
    /// names file, line and column where it can.
    #[error("{0}")]
    Limit(LimitExceeded),
    /// A [`crate::FrameSink`] could not take a frame (a file could not be
    /// written); the message is the sink's.
    #[error("{0}")]
    Output(String),
}

impl Problem {
    /// Whether the input (the text, the options) is at fault, rather than
    /// the machinery: a command-line tool exits with status 2 for these.
    pub fn is_input_error(&self) -> bool {
        match self {
            Problem::Unreadable(_)
            | Problem::NotSpokenBy { .. }
            | Problem::Soundless { .. }
            | Problem::NoAudio(_)
            | Problem::Limit(_)
            | Problem::Unanimatable { .. } => true,
            Problem::Motor { .. } | Problem::Audio(_) | Problem::Output(_) => false,
        }
    }
}

fn located(file: &str, pos: &Option<SourcePos>) -> String {
    match pos {
        Some(p) => format!("{file}:{}:{}", p.line, p.column),
        None => file.to_string(),
    }
}

/// A text that cannot be read, and where reading stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ReadError {
    /// For people: names the file, line and column.
    pub message: String,
    /// The file as the caller named it.
    pub file: String,
    /// Where reading stopped (1-based line and column), when it has a place.
    pub pos: Option<SourcePos>,
}

impl From<BmlError> for ReadError {
    fn from(e: BmlError) -> ReadError {
        ReadError {
            message: e.to_string(),
            file: e.file,
            pos: Some(e.pos),
        }
    }
}

/// A realization that stopped, and the warnings gathered until then.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{problem}")]
pub struct Refusal {
    pub problem: Problem,
    pub warnings: Vec<Warning>,
}

impl Refusal {
    pub fn new(problem: Problem, warnings: Vec<Warning>) -> Refusal {
        Refusal { problem, warnings }
    }
}
