//! The two wrists of a two-handed gesture: do their phases start and end
//! together, and how far is one from the other's mirror image?
//!
//! Each wrist's track is split into rest-to-rest strokes ([`segment_strokes`]);
//! a left and a right stroke that overlap in time by at least 80 % of the longer
//! one are a pair — the two arms' parts of one phase (a preparation, a stroke,
//! a retraction). For each pair: the lag of the left stroke's onset and end
//! behind the right one's — where each wrist's speed first rises above and
//! last falls below 5 % of its own peak in the pair, so two hands moving
//! different distances on one time course have no lag, and the slow drift
//! of a hold does not count as motion — and the mirror error, the RMS distance of the left
//! wrist from the right wrist mirrored in the body's midsagittal plane, after
//! the mean difference is taken out (so a gesture mirrored about a plane
//! beside the midline, or with one hand higher, still counts as a mirror
//! image; a phase lag or a different shape does not). Two hands that trace
//! mirror images with the same timing (MURML `SymMS`) give a mirror error
//! near 0; a two-handed gesture whose hands do different things does not,
//! which is why the mirror error has no band: the timing has (one frame).

use gestus_body::{Body, Pose};
use nalgebra::Vector3;
use serde::Serialize;

use crate::checks::Status;
use crate::error::AnalysisError;
use crate::segment::{segment_strokes, Segment, SegmentOptions};

/// Largest lag between the two arms' phase onsets or ends, in frames.
pub const MAX_PHASE_LAG_FRAMES: f64 = 1.0;

/// One phase performed by both arms.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhasePair {
    /// Left wrist's motion onset and end in the pair, seconds.
    pub left: (f64, f64),
    /// Right wrist's motion onset and end in the pair, seconds.
    pub right: (f64, f64),
    /// Left onset minus right onset, seconds.
    pub onset_lag: f64,
    /// Left end minus right end, seconds.
    pub end_lag: f64,
    /// RMS distance of the left wrist from the mirrored right wrist over the
    /// pair's frames, mean difference removed, metres.
    pub mirror_error: f64,
}

/// The paired phases of a clip and the timing check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BimanualReport {
    pub pairs: Vec<PhasePair>,
    /// The largest |lag| of any pair's onset or end, in frames (0 without pairs).
    pub max_lag_frames: f64,
    /// Pass when every pair is within [`MAX_PHASE_LAG_FRAMES`]; not
    /// applicable without pairs.
    pub status: Status,
    pub band: &'static str,
}

/// Pairs the strokes of the two wrists' tracks (world positions, one per
/// frame) and measures their lags and mirror errors; `lateral` is the body's
/// left-right axis (from the right shoulder to the left, any length).
pub fn bimanual_timing(
    left: &[Vector3<f64>],
    right: &[Vector3<f64>],
    fps: f64,
    lateral: &Vector3<f64>,
    options: &SegmentOptions,
) -> Result<BimanualReport, AnalysisError> {
    if left.len() != right.len() {
        return Err(AnalysisError::UnequalTracks {
            left: left.len(),
            right: right.len(),
        });
    }
    let axis = lateral
        .try_normalize(1e-12)
        .filter(|a| a.iter().all(|c| c.is_finite()))
        .ok_or(AnalysisError::NoLateralAxis)?;
    let ls = segment_strokes(left, fps, options)?;
    let rs = segment_strokes(right, fps, options)?;
    let mut pairs = Vec::new();
    let mut taken = vec![false; rs.len()];
    for l in &ls {
        let best = rs
            .iter()
            .enumerate()
            .filter(|(k, _)| !taken[*k])
            .map(|(k, r)| (k, overlap(l, r)))
            .filter(|(k, o)| *o * 5 >= 4 * l.len().max(rs[*k].len()))
            .max_by_key(|(_, o)| *o);
        let Some((k, _)) = best else { continue };
        taken[k] = true;
        let r = &rs[k];
        let t = |i: usize| i as f64 / fps;
        let (a, b) = (l.start.min(r.start), l.end.max(r.end));
        let (lo, le) = moving_span(&left[a..=b], fps);
        let (ro, re) = moving_span(&right[a..=b], fps);
        pairs.push(PhasePair {
            left: (t(a + lo), t(a + le)),
            right: (t(a + ro), t(a + re)),
            onset_lag: t(lo) - t(ro),
            end_lag: t(le) - t(re),
            mirror_error: mirror_error(&left[a..=b], &right[a..=b], &axis),
        });
    }
    let max_lag_frames = pairs
        .iter()
        .map(|p| p.onset_lag.abs().max(p.end_lag.abs()) * fps)
        .fold(0.0, f64::max);
    let status = if pairs.is_empty() {
        Status::NotApplicable
    } else if max_lag_frames <= MAX_PHASE_LAG_FRAMES + 1e-6 {
        Status::Pass
    } else {
        Status::Fail
    };
    Ok(BimanualReport {
        pairs,
        max_lag_frames,
        status,
        band: "both arms' phase onsets and ends within 1 frame",
    })
}

/// [`bimanual_timing`] of a body's poses: the wrists' centres
/// (`l_wrist`, `r_wrist`) at every pose, mirrored in the plane between the
/// shoulders (`l_shoulder`, `r_shoulder`) at rest.
pub fn bimanual_timing_of_poses(
    body: &Body,
    poses: &[Pose],
    fps: f64,
    options: &SegmentOptions,
) -> Result<BimanualReport, AnalysisError> {
    let joint = |name: &'static str| body.joint_id(name).ok_or(AnalysisError::NoJoint(name));
    let (l, r) = (joint("l_wrist")?, joint("r_wrist")?);
    let rest = body.forward(&body.rest_pose());
    let lateral = rest.position[joint("l_shoulder")?] - rest.position[joint("r_shoulder")?];
    let (mut left, mut right) = (
        Vec::with_capacity(poses.len()),
        Vec::with_capacity(poses.len()),
    );
    let mut frames = body.forward(&body.zero_pose());
    for pose in poses {
        body.forward_into(pose, &mut frames);
        left.push(frames.position[l]);
        right.push(frames.position[r]);
    }
    bimanual_timing(&left, &right, fps, &lateral, options)
}

/// The first and last frame at which a wrist moves faster than 5 % of its
/// peak speed over `positions` (frame-to-frame speed, assigned to the later
/// frame of each pair).
fn moving_span(positions: &[Vector3<f64>], fps: f64) -> (usize, usize) {
    let v: Vec<f64> = positions
        .windows(2)
        .map(|w| (w[1] - w[0]).norm() * fps)
        .collect();
    let peak = v.iter().copied().fold(0.0, f64::max);
    let moving = |s: &f64| *s > 0.05 * peak && peak > 0.0;
    let first = v.iter().position(moving).map_or(0, |i| i + 1);
    let last = v.iter().rposition(moving).map_or(0, |i| i + 1);
    (first, last)
}

/// Frames two strokes share.
fn overlap(a: &Segment, b: &Segment) -> usize {
    let (s, e) = (a.start.max(b.start), a.end.min(b.end));
    if e >= s {
        e - s + 1
    } else {
        0
    }
}

/// RMS of (left − mirrored right) about its mean; the mirror flips the
/// component along `axis` (unit).
fn mirror_error(left: &[Vector3<f64>], right: &[Vector3<f64>], axis: &Vector3<f64>) -> f64 {
    let diffs: Vec<Vector3<f64>> = left
        .iter()
        .zip(right)
        .map(|(l, r)| l - (r - axis * (2.0 * axis.dot(r))))
        .collect();
    let n = diffs.len().max(1) as f64;
    let mean = diffs.iter().sum::<Vector3<f64>>() / n;
    (diffs.iter().map(|d| (d - mean).norm_squared()).sum::<f64>() / n).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A minimum-jerk move from `a` to `b` between frames `f0` and `f1`,
    /// resting before and after, `n` frames in all.
    fn track(
        n: usize,
        f0: usize,
        f1: usize,
        a: Vector3<f64>,
        b: Vector3<f64>,
    ) -> Vec<Vector3<f64>> {
        (0..n)
            .map(|i| {
                let tau = ((i as f64 - f0 as f64) / (f1 - f0) as f64).clamp(0.0, 1.0);
                let s = tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
                a + (b - a) * s
            })
            .collect()
    }

    #[test]
    fn mirror_images_in_step_pass_with_no_mirror_error() {
        let fps = 120.0;
        let r = track(
            240,
            30,
            150,
            Vector3::new(-0.2, 1.0, 0.3),
            Vector3::new(-0.35, 1.2, 0.4),
        );
        // The left one mirrored about x = 0.05 (beside the midline).
        let l: Vec<_> = r
            .iter()
            .map(|p| Vector3::new(0.1 - p.x, p.y, p.z))
            .collect();
        let rep = bimanual_timing(&l, &r, fps, &Vector3::x(), &SegmentOptions::default()).unwrap();
        assert_eq!(rep.pairs.len(), 1);
        assert_eq!(rep.status, Status::Pass);
        assert!(rep.max_lag_frames < 1e-9);
        assert!(rep.pairs[0].mirror_error < 1e-12, "{:?}", rep.pairs[0]);
    }

    #[test]
    fn a_lagging_arm_fails_and_shows_in_the_mirror_error() {
        let fps = 120.0;
        let r = track(
            240,
            30,
            150,
            Vector3::new(-0.2, 1.0, 0.3),
            Vector3::new(-0.35, 1.2, 0.4),
        );
        // 11 frames (91.7 ms) later, as the broom utterance's arms were.
        let l: Vec<_> = track(
            240,
            30,
            161,
            Vector3::new(0.2, 1.0, 0.3),
            Vector3::new(0.35, 1.2, 0.4),
        );
        let rep = bimanual_timing(&l, &r, fps, &Vector3::x(), &SegmentOptions::default()).unwrap();
        assert_eq!(rep.status, Status::Fail);
        let p = &rep.pairs[0];
        assert!((p.end_lag - 11.0 / fps).abs() < 1.5 / fps, "{p:?}");
        assert!(p.onset_lag.abs() < 1.5 / fps, "{p:?}");
        assert!(p.mirror_error > 0.005, "{p:?}");
    }

    #[test]
    fn strokes_at_different_times_are_not_paired() {
        let fps = 120.0;
        let r = track(
            300,
            20,
            100,
            Vector3::new(-0.2, 1.0, 0.3),
            Vector3::new(-0.3, 1.2, 0.4),
        );
        let l = track(
            300,
            150,
            250,
            Vector3::new(0.2, 1.0, 0.3),
            Vector3::new(0.3, 1.2, 0.4),
        );
        let rep = bimanual_timing(&l, &r, fps, &Vector3::x(), &SegmentOptions::default()).unwrap();
        assert!(rep.pairs.is_empty());
        assert_eq!(rep.status, Status::NotApplicable);
    }
}
