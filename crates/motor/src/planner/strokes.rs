//! Wrist strokes from the plan's movement constraints.

use gestus_plan::Movement;
use gestus_trajectory::{Stroke, StrokeProfile};
use nalgebra::Vector3;

/// The trajectory's speed profile for a gesture's stroke movements.
pub(super) fn stroke_profile(p: gestus_plan::StrokeProfile) -> StrokeProfile {
    match p {
        gestus_plan::StrokeProfile::Smooth => StrokeProfile::Smooth,
        gestus_plan::StrokeProfile::Brisk => StrokeProfile::Brisk,
    }
}

/// The strokes of one movement segment lasting `duration`, from `from`.
pub(super) fn movement_strokes(
    m: &Movement,
    from: Option<Vector3<f64>>,
    duration: f64,
) -> Vec<Stroke> {
    let share = |points: &[Vector3<f64>]| -> Vec<f64> {
        // Split the duration by chord lengths (equal shares without a start).
        let mut lengths = Vec::with_capacity(points.len());
        let mut prev = from;
        for p in points {
            lengths.push(prev.map_or(1.0, |q| (p - q).norm()));
            prev = Some(*p);
        }
        let total: f64 = lengths.iter().sum();
        if total <= 0.0 {
            vec![duration / points.len() as f64; points.len()]
        } else {
            lengths.iter().map(|l| duration * l / total).collect()
        }
    };
    match m {
        Movement::Linear { end, .. } => vec![Stroke::linear(*end).lasting(duration)],
        Movement::Via { via, end, .. } => {
            let mut points = via.clone();
            points.push(*end);
            let d = share(&points);
            points
                .iter()
                .zip(d)
                .map(|(p, d)| Stroke::linear(*p).lasting(d))
                .collect()
        }
        Movement::Curve { via, end, .. } => {
            let start = from.or_else(|| m.start_point());
            let mut points = vec![];
            points.extend(via.iter().copied());
            points.push(*end);
            match (via.len(), start) {
                (0, _) => vec![Stroke::linear(*end).lasting(duration)],
                (1, Some(a)) => {
                    // A quadratic Bézier through the via point at its middle:
                    // control point c with (a + 2c + b)/4 = via.
                    let c = via[0] * 2.0 - (a + end) * 0.5;
                    vec![Stroke::curved(c, *end).lasting(duration)]
                }
                (_, Some(a)) => curved_through(a, &points, &share(&points)),
                (_, None) => {
                    // Without a start, the first point starts the curve.
                    let d = share(&points);
                    let rest: Vec<f64> = d[1..].to_vec();
                    let mut strokes = vec![Stroke::linear(points[0]).lasting(d[0])];
                    strokes.extend(curved_through(points[0], &points[1..], &rest));
                    strokes
                }
            }
        }
        Movement::Chop { .. } => Vec::new(),
    }
}

/// Curved strokes from `a` through `points` (the last one the end), one per
/// point, lasting `durations`: a C1 chain of quadratic Béziers whose tangents
/// at the points are the Catmull–Rom tangents (Catmull & Rom 1974)
/// (P_{i+1} − P_{i−1})/2, each stroke bent towards the intersection of its
/// end tangents (or, where they do not meet ahead of both points, towards the
/// control point that puts the tangent curve's midpoint on the Bézier). The
/// S-spline through their control polygons passes within a few millimetres
/// of the points, smoothly, and every stroke being curved, the composition
/// times the whole movement by the two-thirds power law.
pub(super) fn curved_through(
    a: Vector3<f64>,
    points: &[Vector3<f64>],
    durations: &[f64],
) -> Vec<Stroke> {
    let mut all = Vec::with_capacity(points.len() + 1);
    all.push(a);
    all.extend_from_slice(points);
    let n = all.len();
    let mut tangent: Vec<Vector3<f64>> = (0..n)
        .map(|i| {
            if i == 0 || i + 1 == n {
                Vector3::zeros()
            } else {
                (all[i + 1] - all[i - 1]) * 0.5
            }
        })
        .collect();
    if n >= 3 {
        // The ends: the tangent that makes the end piece a parabola.
        tangent[0] = (all[1] - all[0]) * 2.0 - tangent[1];
        tangent[n - 1] = (all[n - 1] - all[n - 2]) * 2.0 - tangent[n - 2];
    }
    let mut strokes = Vec::with_capacity(n - 1);
    for i in 0..n - 1 {
        let (p, q, tp, tq) = (all[i], all[i + 1], tangent[i], tangent[i + 1]);
        // c = p + α·tp = q − β·tq in the least-squares sense.
        let m = nalgebra::Matrix3x2::from_columns(&[tp, tq]);
        let meet = (m.transpose() * m)
            .try_inverse()
            .map(|inv| inv * (m.transpose() * (q - p)));
        let midpoint_rule = (p + q) * 0.5 + (tp - tq) * 0.25;
        let c = match meet {
            Some(ab) if ab[0] > 0.05 && ab[1] > 0.05 && ab[0] < 1.0 && ab[1] < 1.0 => {
                p + tp * ab[0]
            }
            _ => midpoint_rule,
        };
        let stroke = if (c - (p + q) * 0.5).norm() < 1e-6 {
            Stroke::linear(q)
        } else {
            Stroke::curved(c, q)
        };
        strokes.push(stroke.lasting(durations[i]));
    }
    strokes
}
