//! Building a velocity curve piece by piece: bells, holds, via-point pieces and brisk
//! pieces, each a quintic Hermite from the state the last one ended in.

use super::{ArcState, Piece, VelocityCurve, BRISK_PEAK, BRISK_PEAK_TO_MEAN};
use crate::arc_length::{hermite5, poly5};
use crate::error::{check_duration_value, TrajectoryError};

/// Builds a velocity curve piece by piece; each piece starts where the last ended, with
/// the same s, ṡ and s̈.
#[derive(Debug, Clone)]
pub struct VelocityCurveBuilder {
    pieces: Vec<Piece>,
    t: f64,
    state: ArcState,
    error: Option<TrajectoryError>,
}

impl Default for VelocityCurveBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl VelocityCurveBuilder {
    /// Starts at rest at s = 0, t = 0.
    pub fn new() -> Self {
        Self::from_state(0.0, 0.0)
    }

    /// Starts at s = 0 moving with `speed` and `acceleration` (a take-over).
    pub fn from_state(speed: f64, acceleration: f64) -> Self {
        let mut b = VelocityCurveBuilder {
            pieces: Vec::new(),
            t: 0.0,
            state: ArcState {
                s: 0.0,
                speed,
                acceleration,
            },
            error: None,
        };
        for (name, v) in [("start speed", speed), ("start acceleration", acceleration)] {
            if !v.is_finite() && b.error.is_none() {
                b.error = Some(TrajectoryError::InvalidParameter {
                    name,
                    value: v,
                    expected: "a finite number",
                });
            }
        }
        if speed < 0.0 && b.error.is_none() {
            b.error = Some(TrajectoryError::InvalidParameter {
                name: "start speed",
                value: speed,
                expected: "a speed ≥ 0 along the path",
            });
        }
        b
    }

    /// Current state at the end of the pieces so far.
    pub fn state(&self) -> ArcState {
        self.state
    }

    /// Current end time.
    pub fn time(&self) -> f64 {
        self.t
    }

    fn fail(&mut self, e: TrajectoryError) {
        if self.error.is_none() {
            self.error = Some(e);
        }
    }

    fn check_common(&mut self, length: f64, duration: f64) -> bool {
        if self.error.is_some() {
            return false;
        }
        if let Err(e) = check_duration_value("stroke duration", duration) {
            self.fail(e);
            return false;
        }
        if !(length.is_finite() && length >= 0.0) {
            self.fail(TrajectoryError::InvalidParameter {
                name: "stroke length",
                value: length,
                expected: "a finite length ≥ 0 m",
            });
            return false;
        }
        true
    }

    fn at_rest(&mut self, what: &'static str) -> bool {
        let st = self.state;
        if st.speed.abs() > 1e-12 || st.acceleration.abs() > 1e-9 {
            self.fail(TrajectoryError::InvalidParameter {
                name: what,
                value: st.speed,
                expected: "a rest before it (speed 0): use `to` to leave a moving state",
            });
            return false;
        }
        true
    }

    /// Pushes the quintic to (s + length, speed, acceleration) over `duration`.
    fn push(&mut self, length: f64, speed: f64, acceleration: f64, duration: f64) {
        let st = self.state;
        let c = hermite5(
            duration,
            st.s,
            st.speed,
            st.acceleration,
            st.s + length,
            speed,
            acceleration,
        );
        if let Some((t, v)) = min_speed(&c, duration) {
            if v < -1e-9 * (length / duration).max(st.speed).max(speed).max(1e-9) {
                self.fail(TrajectoryError::NonMonotoneTiming {
                    time: self.t + t,
                    speed: v,
                    hint: "give the piece a duration that suits its length and end speeds",
                });
                return;
            }
        }
        self.pieces.push(Piece {
            t0: self.t,
            h: duration,
            c,
        });
        self.t += duration;
        self.state = ArcState {
            s: st.s + length,
            speed,
            acceleration,
        };
    }

    /// A rest-to-rest minimum-jerk bell over `length` in `duration`.
    pub fn bell(mut self, length: f64, duration: f64) -> Self {
        if self.check_common(length, duration) && self.at_rest("bell") {
            self.push(length, 0.0, 0.0, duration);
        }
        self
    }

    /// A rest-to-rest bell peaking at `peak` × duration (0.05 ≤ peak ≤ 0.95).
    pub fn asymmetric_bell(mut self, length: f64, duration: f64, peak: f64) -> Self {
        if !(peak.is_finite() && (0.05..=0.95).contains(&peak)) {
            self.fail(TrajectoryError::InvalidParameter {
                name: "peak time fraction",
                value: peak,
                expected: "a fraction of the duration in [0.05, 0.95]",
            });
            return self;
        }
        if self.check_common(length, duration) && self.at_rest("asymmetric bell") {
            // Each side is half a minimum-jerk bell scaled to its own duration; both reach the
            // same peak speed 1.875 D/T with zero acceleration, so the join is C2.
            let v_peak = 1.875 * length / duration;
            self.push(peak * length, v_peak, 0.0, peak * duration);
            self.push((1.0 - peak) * length, 0.0, 0.0, (1.0 - peak) * duration);
        }
        self
    }

    /// An abrupt halt: covers `length` by `duration`, with the braking compressed into the
    /// last `braking` seconds (braking < duration).
    pub fn halt(mut self, length: f64, duration: f64, braking: f64) -> Self {
        if !(braking.is_finite() && braking > 0.0 && braking < duration) {
            self.fail(TrajectoryError::InvalidParameter {
                name: "braking time",
                value: braking,
                expected: "a positive time shorter than the halt's duration",
            });
            return self;
        }
        let peak = (duration - braking) / duration;
        if !(0.05..=0.95).contains(&peak) {
            self.fail(TrajectoryError::InvalidParameter {
                name: "braking time",
                value: braking,
                expected: "between 5 % and 95 % of the halt's duration",
            });
            return self;
        }
        self.asymmetric_bell(length, duration, peak)
    }

    /// Holds still for `duration` seconds (must be at rest).
    pub fn hold(mut self, duration: f64) -> Self {
        if self.check_common(0.0, duration) && self.at_rest("hold") {
            self.push(0.0, 0.0, 0.0, duration);
        }
        self
    }

    /// A piece that travels `length` in `duration` and ends with `speed` and
    /// `acceleration` (minimum jerk between the two states; a via point when speed > 0).
    pub fn to(mut self, length: f64, speed: f64, acceleration: f64, duration: f64) -> Self {
        if self.check_common(length, duration) {
            if !(speed.is_finite() && speed >= 0.0 && acceleration.is_finite()) {
                self.fail(TrajectoryError::InvalidParameter {
                    name: "end speed",
                    value: speed,
                    expected: "a finite speed ≥ 0 and a finite acceleration",
                });
                return self;
            }
            self.push(length, speed, acceleration, duration);
        }
        self
    }

    /// A rest-to-rest brisk stroke ([`StrokeProfile::Brisk`]) over `length` in `duration`.
    pub fn brisk(mut self, length: f64, duration: f64) -> Self {
        if self.check_common(length, duration) && self.at_rest("brisk stroke") {
            self = self.brisk_to(length, 0.0, duration);
        }
        self
    }

    /// A brisk piece from the current state: two quintics meeting at the peak, the first
    /// covering [`BRISK_PEAK`] of the length in that fraction of the time and reaching
    /// [`BRISK_PEAK_TO_MEAN`] × length / duration with zero acceleration (the join is C2),
    /// the second braking to `speed`. From rest to rest each half is the quintic Hermite
    /// s(u) = r·(a u³ + b u⁴ + c u⁵) with speed ratio r = 1 / BRISK_PEAK_TO_MEAN; it moves
    /// forward for r ≥ 0.4. When the current or the end speed is too high for a peak (a
    /// take-over, a fast via point) or a half would move backwards, the piece is the
    /// single minimum-jerk quintic between the two states, as [`Self::to`].
    pub fn brisk_to(mut self, length: f64, speed: f64, duration: f64) -> Self {
        if !self.check_common(length, duration) {
            return self;
        }
        let st = self.state;
        let (t1, t2) = (BRISK_PEAK * duration, (1.0 - BRISK_PEAK) * duration);
        let s1 = BRISK_PEAK * length;
        let peak = BRISK_PEAK_TO_MEAN * length / duration;
        let forward = |s0: f64, v0: f64, a0: f64, len: f64, v1: f64, h: f64| {
            let c = hermite5(h, s0, v0, a0, s0 + len, v1, 0.0);
            min_speed(&c, h).is_none_or(|(_, v)| v >= -1e-9 * peak.max(1e-9))
        };
        let peaked = length > 0.0
            && speed.is_finite()
            && peak > 1.05 * st.speed.max(speed)
            && forward(st.s, st.speed, st.acceleration, s1, peak, t1)
            && forward(0.0, peak, 0.0, length - s1, speed, t2);
        if peaked {
            self.push(s1, peak, 0.0, t1);
            self.push(length - s1, speed, 0.0, t2);
            self
        } else {
            self.to(length, speed, 0.0, duration)
        }
    }

    /// Finishes the curve.
    pub fn build(self) -> Result<VelocityCurve, TrajectoryError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        if self.pieces.is_empty() {
            return Err(TrajectoryError::TooFewPoints {
                what: "a velocity curve (pieces)",
                needed: 1,
                got: 0,
            });
        }
        Ok(VelocityCurve::from_pieces(self.pieces))
    }
}

/// Smallest speed of a quintic piece on [0, h]: checks the ends and every root of s̈.
pub(super) fn min_speed(c: &[f64; 6], h: f64) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    let mut consider = |x: f64| {
        let v = poly5(c, x).1;
        if best.is_none_or(|(_, b)| v < b) {
            best = Some((x, v));
        }
    };
    consider(0.0);
    consider(h);
    const STEPS: usize = 64;
    let acc = |x: f64| poly5(c, x).2;
    let mut xa = 0.0;
    let mut fa = acc(0.0);
    for j in 1..=STEPS {
        let xb = h * j as f64 / STEPS as f64;
        let fb = acc(xb);
        if fa == 0.0 {
            consider(xa);
        } else if fa * fb < 0.0 {
            let (mut lo, mut hi, mut flo) = (xa, xb, fa);
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                let fm = acc(m);
                if fm * flo <= 0.0 {
                    hi = m;
                } else {
                    lo = m;
                    flo = fm;
                }
            }
            consider(0.5 * (lo + hi));
        }
        xa = xb;
        fa = fb;
    }
    best
}
