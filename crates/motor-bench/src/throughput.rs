//! Whole-body throughput: agent-frames per second rendering a 10 s
//! two-arm gesture sequence with hand shapes.

use std::time::Instant;

use gestus_body::Body;
use gestus_plan::{
    ConstraintKind, CurveShape, HeadMovementKind, Limbs, Movement, MovementPlan, PlannedGesture,
    PlannedHeadMovement, Side, Symmetry, SyncPoints, TimeWindow, TimedConstraint,
};
use nalgebra::Vector3;

/// A 10 s sequence of two-arm and one-arm gestures with hand shapes, palm
/// orientations, straight and curved strokes and a nod: five gestures of
/// 2 s, each starting before the previous one has retracted.
pub fn ten_second_sequence() -> MovementPlan {
    let mut flat = [0.0; 20];
    flat[1] = 0.3;
    let mut fist = [0.0; 20];
    for f in 0..4 {
        fist[4 + 4 * f] = 1.4;
        fist[6 + 4 * f] = 1.5;
        fist[7 + 4 * f] = 1.0;
    }
    fist[0] = 0.6;
    fist[2] = 0.5;
    fist[3] = 0.6;
    let mut point = fist;
    point[4] = 0.0;
    point[6] = 0.0;
    point[7] = 0.0;
    let shapes = [flat, fist, point, flat, fist];
    let mut gestures = Vec::new();
    for (i, shape) in shapes.iter().enumerate() {
        let t = 2.0 * i as f64;
        let sync = SyncPoints::from_stroke(t, t + 0.5, t + 0.8, t + 1.1, t + 1.5, t + 2.2);
        let limbs = if i % 2 == 0 {
            Limbs::Both {
                dominant: Side::Right,
                symmetry: Some(Symmetry::LEFT_RIGHT),
            }
        } else {
            Limbs::Right
        };
        let mut g = PlannedGesture::new(&format!("g{i}"), limbs, sync);
        let lift = 0.05 * (i % 3) as f64;
        for side in limbs.sides() {
            let m = if side == Side::Right { 1.0 } else { -1.0 };
            let p = |x: f64, y: f64, z: f64| Vector3::new(x * m, y, z);
            let a = p(-0.25, 1.10 + lift, 0.30);
            let b = p(-0.10, 1.30 + lift, 0.38);
            g.constraints.push(TimedConstraint::new(
                side,
                TimeWindow::at(t + 0.5),
                ConstraintKind::HandLocation(a),
            ));
            let movement = if i % 2 == 0 {
                Movement::Linear {
                    start: None,
                    end: b,
                }
            } else {
                Movement::Curve {
                    start: None,
                    end: b,
                    normal: Vector3::z(),
                    shape: CurveShape::LeftC,
                    extent: 0.5,
                    roundness: 0.0,
                    skewedness: 0.0,
                    via: vec![p(-0.22, 1.25 + lift, 0.34)],
                }
            };
            g.constraints.push(TimedConstraint::new(
                side,
                TimeWindow::new(t + 0.5, t + 1.1),
                ConstraintKind::Movement(movement),
            ));
            g.constraints.push(TimedConstraint::new(
                side,
                TimeWindow::new(t + 0.5, t + 1.5),
                ConstraintKind::PalmNormal(Vector3::new(m, 0.0, 0.0)),
            ));
            g.constraints.push(TimedConstraint::new(
                side,
                TimeWindow::new(t + 0.5, t + 1.5),
                ConstraintKind::HandShape(*shape),
            ));
        }
        g.sort_constraints();
        gestures.push(g);
    }
    MovementPlan {
        gestures,
        head_movements: vec![PlannedHeadMovement {
            id: "nod".into(),
            kind: HeadMovementKind::Nod,
            amount: 0.15,
            repetitions: 2,
            sync: SyncPoints::from_stroke(4.6, 4.7, 5.0, 5.3, 5.5, 5.8),
        }],
        ..Default::default()
    }
}

/// Throughput of rendering the sequence at one frame rate.
pub struct Throughput {
    pub frames_per_render: usize,
    /// Agent-frames per second of the fastest and of the median render.
    pub best: f64,
    pub median: f64,
    pub warnings: usize,
}

/// Render the sequence `repeats` times at `fps` (planning, program
/// formation, IK every frame and the clip), timing each render.
pub fn throughput(body: &Body, fps: f64, repeats: usize) -> Throughput {
    let plan = ten_second_sequence();
    let mut rates = Vec::with_capacity(repeats);
    let mut frames = 0;
    let mut warnings = 0;
    for _ in 0..repeats {
        let t0 = Instant::now();
        match gestus_motor::render(&plan, body, fps) {
            Ok((clip, w)) => {
                let seconds = t0.elapsed().as_secs_f64();
                frames = clip.len();
                warnings = w.len();
                rates.push(frames as f64 / seconds);
            }
            Err(e) => panic!("the benchmark plan must render: {e}"),
        }
    }
    rates.sort_by(|a, b| b.total_cmp(a));
    Throughput {
        frames_per_render: frames,
        best: rates[0],
        median: rates[rates.len() / 2],
        warnings,
    }
}
