//! Timing a curved path by the two-thirds power law (Lacquaniti, Terzuolo & Viviani
//! 1983): the path's second length w(s) = ∫ κ_e^(1/3) ds run at a constant rate.

use super::builder::min_speed;
use super::{ArcState, Piece, VelocityCurve, VelocityCurveBuilder};
use crate::arc_length::{hermite5, ArcLengthMap};
use crate::error::{check_duration_value, TrajectoryError};
use crate::position_curve::PositionCurve;

impl VelocityCurve {
    /// A velocity curve that follows the two-thirds power law along the path
    /// (Lacquaniti, Terzuolo & Viviani 1983: v = K·κ^(−1/3)) between a smooth start from
    /// rest and a smooth stop, over `duration` seconds.
    ///
    /// The path gets a second length, w(s) = ∫ κ_e(s)^(1/3) ds, with κ_e = √(κ² + κ₀²)
    /// (κ₀ = [`POWER_LAW_FLOOR`]/L, so a straight stretch has a finite speed) blended towards a
    /// constant over the first and last [`POWER_LAW_TAPER`] of the path (an S-spline that
    /// leaves a rest point has unbounded curvature there) and smoothed along the path over
    /// [`POWER_LAW_SMOOTHING`] × L. w runs with constant rate, reached and left
    /// over [`POWER_LAW_RAMP`] of the duration each by half a minimum-jerk bell; then
    /// v = ẇ / κ_e^(1/3): exactly the power law wherever the rate is constant. The curve is
    /// C2 when the path's curvature is C1 along it (a B-spline of order ≥ 5).
    pub fn power_law(
        curve: &PositionCurve,
        arc: &ArcLengthMap,
        duration: f64,
    ) -> Result<Self, TrajectoryError> {
        check_duration_value("velocity curve duration", duration)?;
        let length = arc.length();
        if length.is_nan() || length <= 0.0 {
            return Err(TrajectoryError::ZeroLength(
                "a power-law timing needs a path",
            ));
        }
        let law = PowerLawLength::new(curve, arc);
        let total = law.total();
        // w(t): half bell up to the rate r, constant, half bell down (its own curve).
        let ramp = POWER_LAW_RAMP * duration;
        let rate = total / (duration - ramp);
        let w_curve = VelocityCurveBuilder::new()
            .to(0.5 * rate * ramp, rate, 0.0, ramp)
            .to(
                rate * (duration - 2.0 * ramp),
                rate,
                0.0,
                duration - 2.0 * ramp,
            )
            .to(0.5 * rate * ramp, 0.0, 0.0, ramp)
            .build()?;
        // Nodes in time, denser in the ramps; at each the exact (s, ṡ, s̈).
        let mut times = Vec::new();
        for j in 0..POWER_LAW_RAMP_NODES {
            times.push(ramp * j as f64 / POWER_LAW_RAMP_NODES as f64);
        }
        for j in 0..POWER_LAW_MIDDLE_NODES {
            times.push(ramp + (duration - 2.0 * ramp) * j as f64 / POWER_LAW_MIDDLE_NODES as f64);
        }
        for j in 0..=POWER_LAW_RAMP_NODES {
            times.push(duration - ramp + ramp * j as f64 / POWER_LAW_RAMP_NODES as f64);
        }
        let last = times.len() - 1;
        let states: Vec<ArcState> = times
            .iter()
            .enumerate()
            .map(|(j, &t)| {
                if j == 0 {
                    return ArcState::default();
                }
                if j == last {
                    return ArcState {
                        s: length,
                        ..Default::default()
                    };
                }
                let ws = w_curve.eval(t);
                let s = law.arc_length_at(ws.s);
                let (g, dg) = law.rate(s);
                let speed = ws.speed / g;
                ArcState {
                    s,
                    speed,
                    acceleration: (ws.acceleration - dg * speed * speed) / g,
                }
            })
            .collect();
        let mut pieces = Vec::with_capacity(last);
        for j in 0..last {
            let h = times[j + 1] - times[j];
            let (a, b) = (&states[j], &states[j + 1]);
            let c = hermite5(
                h,
                a.s,
                a.speed,
                a.acceleration,
                b.s,
                b.speed,
                b.acceleration,
            );
            if let Some((t, v)) = min_speed(&c, h) {
                if v < -1e-9 * (length / duration) {
                    return Err(TrajectoryError::NonMonotoneTiming {
                        time: times[j] + t,
                        speed: v,
                        hint: "the path's curvature changes too fast for a power-law timing",
                    });
                }
            }
            pieces.push(Piece { t0: times[j], h, c });
        }
        Ok(Self::from_pieces(pieces))
    }
}

/// Fraction of the path at each end over which the power-law weight is blended to a
/// constant.
pub const POWER_LAW_TAPER: f64 = 0.1;
/// Fraction of the duration over which a power-law timing reaches and leaves its rate.
pub const POWER_LAW_RAMP: f64 = 0.2;
const POWER_LAW_RAMP_NODES: usize = 16;
const POWER_LAW_MIDDLE_NODES: usize = 48;
/// The curvature floor κ₀ times the path length: a straight stretch moves as fast as a
/// bend of radius L / this.
pub const POWER_LAW_FLOOR: f64 = 0.2;
/// Width (standard deviation) of the smoothing of the power-law weight, as a fraction of
/// the path length.
pub const POWER_LAW_SMOOTHING: f64 = 0.02;
/// Pieces of the table of w(s).
const POWER_LAW_TABLE: usize = 256;

/// w(s) = ∫ g(s) ds with g the power-law weight κ_e^(1/3) (see
/// [`VelocityCurve::power_law`]), smoothed along the path by a Gaussian of
/// [`POWER_LAW_SMOOTHING`] × L and held as a natural cubic spline, so g is C2 whatever the
/// path's order (the timing's jerk stays continuous); w is its exact integral.
struct PowerLawLength {
    length: f64,
    h: f64,
    g: Vec<f64>,
    /// Second derivatives of the natural cubic spline of g at the nodes.
    m: Vec<f64>,
    w: Vec<f64>,
}

impl PowerLawLength {
    fn new(curve: &PositionCurve, arc: &ArcLengthMap) -> Self {
        let length = arc.length();
        let n = POWER_LAW_TABLE;
        let h = length / n as f64;
        let floor = POWER_LAW_FLOOR / length;
        let raw = |s: f64| {
            let k = arc.point_at(curve, s.clamp(0.0, length)).curvature.norm();
            (k * k + floor * floor).powf(1.0 / 6.0)
        };
        // The weight near the ends blended to its value where the taper ends (a path that
        // leaves a rest point of an S-spline has unbounded curvature there).
        let taper = POWER_LAW_TAPER * length;
        let (edge0, edge1) = (raw(taper), raw(length - taper));
        let tapered: Vec<f64> = (0..=n)
            .map(|i| {
                let s = i as f64 * h;
                if s < taper {
                    edge0 + (raw(s) - edge0) * smooth_blend(s / taper)
                } else if s > length - taper {
                    edge1 + (raw(s) - edge1) * smooth_blend((length - s) / taper)
                } else {
                    raw(s)
                }
            })
            .collect();
        // Gaussian smoothing along the path, the ends held at their values.
        let sigma = POWER_LAW_SMOOTHING * n as f64;
        let reach = (3.0 * sigma).ceil() as isize;
        let kernel: Vec<f64> = (-reach..=reach)
            .map(|j| (-0.5 * (j as f64 / sigma).powi(2)).exp())
            .collect();
        let norm: f64 = kernel.iter().sum();
        let g: Vec<f64> = (0..=n as isize)
            .map(|i| {
                (-reach..=reach)
                    .zip(&kernel)
                    .map(|(j, k)| k * tapered[(i + j).clamp(0, n as isize) as usize])
                    .sum::<f64>()
                    / norm
            })
            .collect();
        let m = natural_spline(h, &g);
        let mut law = PowerLawLength {
            length,
            h,
            g,
            m,
            w: Vec::with_capacity(n + 1),
        };
        let mut total = 0.0;
        law.w.push(0.0);
        for i in 0..n {
            total += law.integral(i, h);
            law.w.push(total);
        }
        law
    }

    fn total(&self) -> f64 {
        self.w.last().copied().unwrap_or(0.0)
    }

    fn interval(&self, s: f64) -> (usize, f64) {
        let n = self.g.len() - 1;
        let i = ((s / self.h).floor().max(0.0) as usize).min(n - 1);
        (i, (s - i as f64 * self.h).clamp(0.0, self.h))
    }

    /// g(s) and g′(s).
    fn rate(&self, s: f64) -> (f64, f64) {
        let (i, v) = self.interval(s.clamp(0.0, self.length));
        let h = self.h;
        let u = h - v;
        let (mi, mj) = (self.m[i], self.m[i + 1]);
        let (gi, gj) = (self.g[i], self.g[i + 1]);
        let value = mi * u * u * u / (6.0 * h)
            + mj * v * v * v / (6.0 * h)
            + (gi / h - mi * h / 6.0) * u
            + (gj / h - mj * h / 6.0) * v;
        let slope = -mi * u * u / (2.0 * h) + mj * v * v / (2.0 * h) - (gi / h - mi * h / 6.0)
            + (gj / h - mj * h / 6.0);
        (value, slope)
    }

    /// ∫ g over the first `v` metres of interval `i`.
    fn integral(&self, i: usize, v: f64) -> f64 {
        let h = self.h;
        let u = h - v;
        let (mi, mj) = (self.m[i], self.m[i + 1]);
        let (gi, gj) = (self.g[i], self.g[i + 1]);
        mi * (h.powi(4) - u.powi(4)) / (24.0 * h)
            + mj * v.powi(4) / (24.0 * h)
            + (gi / h - mi * h / 6.0) * (h * h - u * u) / 2.0
            + (gj / h - mj * h / 6.0) * v * v / 2.0
    }

    /// s with w(s) = `w` (Newton, bracketed in its interval).
    fn arc_length_at(&self, w: f64) -> f64 {
        let n = self.g.len() - 1;
        let i = (self.w.partition_point(|&x| x <= w).max(1) - 1).min(n - 1);
        let (mut lo, mut hi) = (0.0, self.h);
        let span = self.w[i + 1] - self.w[i];
        let mut v = if span > 0.0 {
            ((w - self.w[i]) / span * self.h).clamp(0.0, self.h)
        } else {
            0.0
        };
        for _ in 0..40 {
            let f = self.w[i] + self.integral(i, v) - w;
            if f > 0.0 {
                hi = v;
            } else {
                lo = v;
            }
            if f.abs() <= 1e-14 * self.total().max(1e-12) {
                break;
            }
            let d = self.rate(i as f64 * self.h + v).0;
            let next = if d > 0.0 { v - f / d } else { -1.0 };
            v = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
        }
        (i as f64 * self.h + v).clamp(0.0, self.length)
    }
}

/// Second derivatives of the natural cubic spline through `y` on a grid of spacing `h`
/// (tridiagonal system, Thomas algorithm).
fn natural_spline(h: f64, y: &[f64]) -> Vec<f64> {
    let n = y.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    for i in 1..n - 1 {
        let rhs = 6.0 * (y[i + 1] - 2.0 * y[i] + y[i - 1]) / (h * h);
        let denom = 4.0 - c[i - 1];
        c[i] = 1.0 / denom;
        d[i] = (rhs - d[i - 1]) / denom;
    }
    for i in (1..n - 1).rev() {
        m[i] = d[i] - c[i] * m[i + 1];
    }
    m
}

/// 10x³ − 15x⁴ + 6x⁵ on [0, 1] (zero slope and curvature at both ends), clamped.
pub(crate) fn smooth_blend(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
}
