//! Errors of the analysis: bad sample tracks.

use thiserror::Error;

/// What is wrong with a track handed to the analysis.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AnalysisError {
    #[error("frame rate {0} is not a positive, finite number of frames per second")]
    InvalidFrameRate(f64),
    #[error("too few samples: {what} needs at least {needed}, got {got}")]
    TooFewSamples {
        what: &'static str,
        needed: usize,
        got: usize,
    },
    #[error("sample {0} is not finite: every coordinate must be a finite number of metres")]
    NonFinite(usize),
    #[error("the track does not move: {0}")]
    NoMotion(&'static str),
    #[error("the two wrists' tracks differ in length: {left} frames against {right}")]
    UnequalTracks { left: usize, right: usize },
    #[error("the body's left-right axis is zero or not finite")]
    NoLateralAxis,
    #[error("the body has no joint {0}")]
    NoJoint(&'static str),
}

pub(crate) fn check_track(
    positions: &[nalgebra::Vector3<f64>],
    fps: f64,
    what: &'static str,
    needed: usize,
) -> Result<(), AnalysisError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(AnalysisError::InvalidFrameRate(fps));
    }
    if positions.len() < needed {
        return Err(AnalysisError::TooFewSamples {
            what,
            needed,
            got: positions.len(),
        });
    }
    if let Some(i) = positions
        .iter()
        .position(|p| !p.iter().all(|c| c.is_finite()))
    {
        return Err(AnalysisError::NonFinite(i));
    }
    Ok(())
}
