//! Velocity curves: distance travelled along the path (arc length s) against time, a
//! spline of its own — the double interpolant of Steketee & Badler 1985. Pieces are
//! quintic polynomials joined with equal s, ṡ and s̈ (C2).
//!
//! This module holds the curve itself (pieces, evaluation, retiming); its parts are
//! how strokes are shaped ([`profile`]: stereotyped bells and flicks), how a curve is
//! built piece by piece ([`builder`]) and the two-thirds power law along a path
//! ([`power_law`]).

mod builder;
mod power_law;
mod profile;

pub use builder::VelocityCurveBuilder;
pub use power_law::{POWER_LAW_FLOOR, POWER_LAW_RAMP, POWER_LAW_SMOOTHING, POWER_LAW_TAPER};
pub use profile::{StrokeProfile, VelocityProfile, BRISK_PEAK, BRISK_PEAK_TO_MEAN};

use crate::arc_length::{hermite5, poly5, ArcLengthMap};
use crate::error::{check_duration_value, TrajectoryError};
use crate::position_curve::PositionCurve;

/// Arc length, speed and tangential acceleration at one time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcState {
    /// s (m)
    pub s: f64,
    /// ṡ (m/s)
    pub speed: f64,
    /// s̈ (m/s²)
    pub acceleration: f64,
}

#[derive(Debug, Clone, PartialEq)]
struct Piece {
    t0: f64,
    h: f64,
    c: [f64; 6],
}

/// Arc length against time: piecewise quintic, C2, from t = 0 to its duration.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityCurve {
    pieces: Vec<Piece>,
    starts: Vec<f64>,
}

impl VelocityCurve {
    /// A minimum-jerk bell covering `length` metres in `duration` seconds.
    pub fn minimum_jerk(length: f64, duration: f64) -> Result<Self, TrajectoryError> {
        VelocityCurveBuilder::new().bell(length, duration).build()
    }

    /// The velocity curve the S-spline itself implies: its parametric speed |dx/du| played
    /// with u running uniformly from start to end in `duration` seconds.
    pub fn from_curve_speed(
        curve: &PositionCurve,
        arc: &ArcLengthMap,
        duration: f64,
    ) -> Result<Self, TrajectoryError> {
        check_duration_value("velocity curve duration", duration)?;
        let (lo, hi) = curve.domain();
        let rate = (hi - lo) / duration; // du/dt
        let bps = curve.breakpoints();
        let mut nodes = Vec::new();
        for w in bps.windows(2) {
            for j in 0..8 {
                nodes.push(w[0] + (w[1] - w[0]) * j as f64 / 8.0);
            }
        }
        nodes.push(hi);
        let state = |u: f64, side: f64| {
            let (ds, dds) = crate::arc_length::speed_terms(curve, u, side);
            (arc.arc_length_at(u), ds * rate, dds * rate * rate)
        };
        let mut pieces = Vec::with_capacity(nodes.len());
        let mut prev = state(nodes[0], 1.0);
        prev.0 = 0.0;
        for (j, w) in nodes.windows(2).enumerate() {
            let mut next = state(w[1], -1.0);
            if j + 2 == nodes.len() {
                next.0 = arc.length();
            }
            let t0 = (w[0] - lo) / rate;
            let h = (w[1] - w[0]) / rate;
            pieces.push(Piece {
                t0,
                h,
                c: hermite5(h, prev.0, prev.1, prev.2, next.0, next.1, next.2),
            });
            prev = state(w[1], 1.0);
            prev.0 = next.0;
        }
        Ok(Self::from_pieces(pieces))
    }
    fn from_pieces(pieces: Vec<Piece>) -> Self {
        let starts = pieces.iter().map(|p| p.t0).collect();
        VelocityCurve { pieces, starts }
    }

    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.pieces.last().map(|p| p.t0 + p.h).unwrap_or(0.0)
    }

    /// Total arc length covered (m).
    pub fn length(&self) -> f64 {
        self.eval(self.duration()).s - self.eval(0.0).s
    }

    /// Arc length, speed and acceleration at `t` seconds; outside [0, duration] the state
    /// at the nearer end. Allocation-free.
    #[inline]
    pub fn eval(&self, t: f64) -> ArcState {
        // a NaN time reads as the start, so no NaN ever reaches a frame
        let t = if t.is_nan() {
            0.0
        } else {
            t.clamp(0.0, self.duration())
        };
        let i = (self.starts.partition_point(|&x| x <= t).max(1) - 1).min(self.pieces.len() - 1);
        let p = &self.pieces[i];
        let (s, v, a) = poly5(&p.c, (t - p.t0).min(p.h));
        ArcState {
            s,
            speed: v,
            acceleration: a,
        }
    }

    /// The same shape played over `duration` seconds (isochrony).
    pub fn retimed(&self, duration: f64) -> Result<Self, TrajectoryError> {
        check_duration_value("retimed duration", duration)?;
        let f = duration / self.duration(); // new time = f × old time
        let pieces = self
            .pieces
            .iter()
            .map(|p| {
                let mut c = p.c;
                let mut scale = 1.0;
                for ci in c.iter_mut() {
                    *ci /= scale;
                    scale *= f;
                }
                Piece {
                    t0: p.t0 * f,
                    h: p.h * f,
                    c,
                }
            })
            .collect();
        Ok(Self::from_pieces(pieces))
    }

    /// Times where pieces join.
    pub fn joins(&self) -> Vec<f64> {
        self.starts.iter().skip(1).copied().collect()
    }

    /// The time at which arc length `s` is first reached (bisection; s clamped).
    pub fn time_at(&self, s: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, self.duration());
        for _ in 0..100 {
            let m = 0.5 * (lo + hi);
            if self.eval(m).s < s {
                lo = m;
            } else {
                hi = m;
            }
        }
        hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_jerk_matches_closed_form() {
        let vc = VelocityCurve::minimum_jerk(0.3, 0.8).unwrap();
        for j in 0..=40 {
            let t = 0.8 * j as f64 / 40.0;
            let tau = t / 0.8;
            let s = 0.3 * (10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5));
            let v = 0.3 / 0.8 * 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
            let st = vc.eval(t);
            assert!((st.s - s).abs() < 1e-14);
            assert!((st.speed - v).abs() < 1e-12);
        }
    }

    #[test]
    fn isochrony_same_shape_at_any_duration() {
        let a =
            VelocityCurve::from_profile(VelocityProfile::AsymmetricBell { peak: 0.4 }, 0.3, 0.5)
                .unwrap();
        let b = a.retimed(1.5).unwrap();
        let c =
            VelocityCurve::from_profile(VelocityProfile::AsymmetricBell { peak: 0.4 }, 0.3, 1.5)
                .unwrap();
        for j in 0..=50 {
            let tau = j as f64 / 50.0;
            assert!((a.eval(tau * 0.5).s - b.eval(tau * 1.5).s).abs() < 1e-14);
            assert!((b.eval(tau * 1.5).s - c.eval(tau * 1.5).s).abs() < 1e-14);
            assert!((a.eval(tau * 0.5).speed - 3.0 * b.eval(tau * 1.5).speed).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_durations_and_backwards_pieces() {
        assert!(matches!(
            VelocityCurve::minimum_jerk(0.3, 0.0),
            Err(TrajectoryError::InvalidDuration { .. })
        ));
        assert!(matches!(
            VelocityCurve::minimum_jerk(0.3, -1.0),
            Err(TrajectoryError::InvalidDuration { .. })
        ));
        assert!(matches!(
            VelocityCurve::minimum_jerk(0.3, f64::NAN),
            Err(TrajectoryError::InvalidDuration { .. })
        ));
        // Moving at 2 m/s and asked to stop after 1 cm in 1 s: it would have to go back.
        let r = VelocityCurveBuilder::from_state(2.0, 0.0)
            .to(0.01, 0.0, 0.0, 1.0)
            .build();
        assert!(
            matches!(r, Err(TrajectoryError::NonMonotoneTiming { .. })),
            "{r:?}"
        );
    }
}
