//! gestus-analysis: measures how lifelike sampled wrist motion is, by the checks of
//! LIFELIKE.md (Morasso 1981; Flash & Hogan 1985; Balasubramanian et al. 2015; Hogan &
//! Sternad 2009; Lacquaniti, Terzuolo & Viviani 1983) on wrist tracks, and checks 13–15
//! (self-penetration, shoulder rise, joint speed) on the whole body, and whether the
//! two arms' phases of two-handed gestures keep one timing. Input is positions in
//! metres, or the body's poses, sampled at a frame rate; no file formats here.

pub mod bimanual;
pub mod body;
pub mod checks;
pub mod error;
pub mod kinematics;
#[cfg(feature = "plot")]
pub mod plot;
pub mod reference;
pub mod report;
pub mod segment;
pub mod smoothness;
pub mod timing_truth;

pub use bimanual::{
    bimanual_timing, bimanual_timing_of_poses, BimanualReport, PhasePair, MAX_PHASE_LAG_FRAMES,
};
pub use body::{analyze_body, format_body_report, BodyReport};
pub use checks::{
    analyze_stroke, corner_frames, isochrony, planarity, power_law_fit, Check, CheckOptions,
    PowerLawFit, Status, StrokeReport,
};
pub use error::AnalysisError;
pub use kinematics::{accelerations, curvatures, path_length, speeds, velocities};
pub use reference::{SpeedReference, BRISK_PEAK, BRISK_PEAK_TO_MEAN};
pub use report::{analyze_track, format_report, TrackReport};
pub use segment::{segment_strokes, Segment, SegmentOptions};
pub use smoothness::{
    ldj_rate_change, log_dimensionless_jerk, sparc, sparc_of_track, SparcOptions, LDJ_REST_PADDING,
};
pub use timing_truth::{
    format_timing_report, timing_truth, BodyPart, PredictedWindow, TimingBreak, TimingTruthReport,
};
