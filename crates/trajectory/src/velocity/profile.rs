//! Stereotyped speed profiles of one stroke: the minimum-jerk bell, asymmetric bells,
//! an abrupt halt and the brisk flick of beats, each a normalised shape played over any
//! length and duration.

use super::{VelocityCurve, VelocityCurveBuilder};
use crate::error::{check_duration_value, TrajectoryError};

/// A stereotyped, normalised speed profile: a shape on [0, 1] that can be played over any
/// path length and any duration (isochrony: shape and timing stay independent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VelocityProfile {
    /// Minimum-jerk bell (Flash & Hogan 1985): s = D(10τ³ − 15τ⁴ + 6τ⁵).
    MinimumJerk,
    /// A bell whose peak is at `peak` × duration (0.05 ≤ peak ≤ 0.95); each side is half a
    /// minimum-jerk bell, so the peak-to-mean ratio stays 1.875.
    AsymmetricBell { peak: f64 },
    /// Moves the whole way by `at` × duration, braking in the last `braking` × duration
    /// before it (an abrupt halt), then holds still until the end.
    Halt { at: f64, braking: f64 },
    /// A flick ([`StrokeProfile::Brisk`]): peaks at [`BRISK_PEAK`] × duration with
    /// [`BRISK_PEAK_TO_MEAN`] times the mean speed.
    Brisk,
}

/// How one stroke's speed rises and falls along its path.
///
/// `Smooth` is the minimum-jerk bell (Flash & Hogan 1985): peak at half the duration,
/// 1.875 × the mean speed, the profile of unhurried reaching and of iconic and deictic
/// strokes. `Brisk` is the flick of a beat or a chop — "a simple flick of the hand"
/// (McNeill 1992, p. 15), "simple bi-phasic flick-like movements" (Shattuck-Hufnagel &
/// Ren 2018): fast, ballistic arm movements reach their peak speed early, with an
/// acceleration phase shorter than the deceleration (Nagasaki 1989), and the hand
/// brakes hard into the beat's end, where its impulse is felt (Pouw et al. 2021). The
/// numbers ([`BRISK_PEAK`], [`BRISK_PEAK_TO_MEAN`]) are our choice within what those
/// describe; each half is still a minimum-jerk piece between its end states, so the
/// stroke stays C2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StrokeProfile {
    #[default]
    Smooth,
    Brisk,
}

/// Time of a brisk stroke's peak speed, as a fraction of its duration.
pub const BRISK_PEAK: f64 = 0.35;
/// Peak speed of a brisk stroke over its mean speed (a minimum-jerk bell: 1.875). At most
/// 2.5: beyond it a rest-to-peak quintic with zero end acceleration moves backwards.
pub const BRISK_PEAK_TO_MEAN: f64 = 2.3;

impl VelocityCurve {
    /// Plays a normalised profile over `length` metres in `duration` seconds.
    pub fn from_profile(
        profile: VelocityProfile,
        length: f64,
        duration: f64,
    ) -> Result<Self, TrajectoryError> {
        check_duration_value("velocity curve duration", duration)?;
        let b = VelocityCurveBuilder::new();
        match profile {
            VelocityProfile::MinimumJerk => b.bell(length, duration),
            VelocityProfile::AsymmetricBell { peak } => b.asymmetric_bell(length, duration, peak),
            VelocityProfile::Brisk => b.brisk(length, duration),
            VelocityProfile::Halt { at, braking } => {
                if !(at.is_finite() && at > 0.0 && at <= 1.0) {
                    return Err(TrajectoryError::InvalidParameter {
                        name: "halt time fraction",
                        value: at,
                        expected: "a fraction of the duration in (0, 1]",
                    });
                }
                let b = b.halt(length, at * duration, braking * duration);
                if at < 1.0 {
                    b.hold((1.0 - at) * duration)
                } else {
                    b
                }
            }
        }
        .build()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn asymmetric_bell_peaks_where_asked_and_is_c2() {
        let vc =
            VelocityCurve::from_profile(VelocityProfile::AsymmetricBell { peak: 0.35 }, 0.4, 1.0)
                .unwrap();
        let mut best = (0.0, 0.0);
        for j in 0..=10_000 {
            let t = j as f64 / 10_000.0;
            let v = vc.eval(t).speed;
            if v > best.1 {
                best = (t, v);
            }
        }
        assert!((best.0 - 0.35).abs() < 2e-4);
        assert!((best.1 - 1.875 * 0.4).abs() < 1e-9);
        let a = vc.eval(0.35 - 1e-9);
        let b = vc.eval(0.35 + 1e-9);
        assert!((a.acceleration - b.acceleration).abs() < 1e-6);
        assert!((vc.length() - 0.4).abs() < 1e-14);
    }

    /// (time of peak / duration, peak speed / mean speed, smallest speed) of a curve.
    fn peak_of(vc: &VelocityCurve) -> (f64, f64, f64) {
        let (d, l) = (vc.duration(), vc.length());
        let (mut best, mut lowest) = ((0.0, 0.0), f64::INFINITY);
        for j in 0..=20_000 {
            let t = d * j as f64 / 20_000.0;
            let v = vc.eval(t).speed;
            lowest = lowest.min(v);
            if v > best.1 {
                best = (t, v);
            }
        }
        (best.0 / d, best.1 / (l / d), lowest)
    }

    #[test]
    fn brisk_stroke_peaks_early_and_high_and_is_c2() {
        let brisk = VelocityCurve::from_profile(VelocityProfile::Brisk, 0.08, 0.25).unwrap();
        let smooth = VelocityCurve::minimum_jerk(0.08, 0.25).unwrap();
        let (tb, rb, lb) = peak_of(&brisk);
        let (ts, rs, _) = peak_of(&smooth);
        assert!((tb - BRISK_PEAK).abs() < 1e-3, "brisk peak at {tb}");
        assert!(
            (rb - BRISK_PEAK_TO_MEAN).abs() < 1e-3,
            "brisk peak/mean {rb}"
        );
        assert!(
            (ts - 0.5).abs() < 1e-3 && (rs - 1.875).abs() < 1e-3,
            "{ts} {rs}"
        );
        assert!(lb >= -1e-12, "moves backwards: {lb}");
        let join = BRISK_PEAK * 0.25;
        let (a, b) = (brisk.eval(join - 1e-9), brisk.eval(join + 1e-9));
        assert!((a.speed - b.speed).abs() < 1e-6);
        assert!((a.acceleration - b.acceleration).abs() < 1e-4);
        let end = brisk.eval(0.25);
        assert!((end.s - 0.08).abs() < 1e-12 && end.speed.abs() < 1e-12);
        // Retimed, the shape stays (isochrony).
        let (t2, r2, _) = peak_of(&brisk.retimed(0.5).unwrap());
        assert!((t2 - tb).abs() < 1e-3 && (r2 - rb).abs() < 1e-3);
    }

    #[test]
    fn brisk_piece_falls_back_to_minimum_jerk_when_it_cannot_peak() {
        // Leaving at 2 m/s, a 0.1 m piece in 0.1 s (mean 1 m/s) has no room for a peak.
        let brisk = VelocityCurveBuilder::from_state(2.0, 0.0)
            .brisk_to(0.1, 0.0, 0.1)
            .build()
            .unwrap();
        let plain = VelocityCurveBuilder::from_state(2.0, 0.0)
            .to(0.1, 0.0, 0.0, 0.1)
            .build()
            .unwrap();
        for j in 0..=10 {
            let t = 0.01 * j as f64;
            assert!((brisk.eval(t).s - plain.eval(t).s).abs() < 1e-12);
        }
    }

    #[test]
    fn halt_stops_then_holds() {
        let vc = VelocityCurve::from_profile(
            VelocityProfile::Halt {
                at: 0.6,
                braking: 0.1,
            },
            0.25,
            1.0,
        )
        .unwrap();
        assert!((vc.eval(0.6).s - 0.25).abs() < 1e-14);
        assert_eq!(vc.eval(0.8).speed, 0.0);
        assert!((vc.eval(0.95).s - 0.25).abs() < 1e-14);
        // braking phase of 0.1 s: speed still high 0.08 s before the halt
        assert!(vc.eval(0.52).speed > 0.5 * vc.eval(0.5).speed);
    }
}
