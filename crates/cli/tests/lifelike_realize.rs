//! End to end: every example in `examples/` realized at 120 fps by the `gestus` binary,
//! then measured by `gestus analyze --json` against LIFELIKE.md. For each wrist stroke:
//! checks 1–5 pass on point-to-point strokes, check 6 (C2: log dimensionless jerk stable
//! when the rate is halved) wherever it applies, check 7 (two-thirds power law) on curved
//! planar strokes, check 8 (speed minima at corners) wherever there are corners; and
//! check 10 on the clip: no DOF outside its range of motion on any frame. On the whole
//! body: check 13 (no arm point deeper than 1 cm in the body's capsules) and check 15
//! (no arm, hand or neck joint turning faster than 1000°/s between frames). Check 9
//! (isochrony) is not asserted: the utterance's synchrony fixes the strokes' durations
//! (docs/motor.md). The speech is timed by the built-in estimator, so the clips do not
//! depend on which speech engine the machine has.

mod common;

use std::path::Path;

use common::{examples, gestus, scratch_dir};
use serde_json::Value;

const FPS: f64 = 120.0;
/// Fastest joint speed a frame-to-frame change may imply, rad/s.
const MAX_JOINT_SPEED: f64 = 10.0;

fn realize(example: &Path, clip: &Path) {
    let out = gestus()
        .arg("realize")
        .arg(example)
        .args(["--speech", "estimator", "--fps", "120", "-o"])
        .arg(clip)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}: {}",
        example.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn analyze(clip: &Path) -> Value {
    let out = gestus()
        .arg("analyze")
        .arg(clip)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}: {}",
        clip.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn check(stroke: &Value, id: u64) -> &Value {
    stroke["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == id)
        .unwrap_or_else(|| panic!("no check {id} in {stroke}"))
}

/// Check 10 and the joint speed: every DOF inside its range on every frame, and no
/// frame-to-frame change faster than a human joint moves.
fn assert_joints_in_range(name: &str, clip: &Value) {
    let dofs = clip["dofs"].as_array().unwrap();
    let frames = clip["frames"].as_array().unwrap();
    let fps = clip["fps"].as_f64().unwrap();
    assert_eq!(fps, FPS);
    let range: Vec<(f64, f64, &str)> = dofs
        .iter()
        .map(|d| {
            (
                d["min"].as_f64().unwrap(),
                d["max"].as_f64().unwrap(),
                d["name"].as_str().unwrap(),
            )
        })
        .collect();
    let mut previous: Option<Vec<f64>> = None;
    for (i, frame) in frames.iter().enumerate() {
        let q: Vec<f64> = frame["q"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(q.len(), range.len());
        for (v, (lo, hi, dof)) in q.iter().zip(&range) {
            assert!(
                *v >= lo - 1e-9 && *v <= hi + 1e-9,
                "{name}: frame {i}: {dof} = {v} outside [{lo}, {hi}] (check 10)"
            );
        }
        if let Some(p) = &previous {
            for ((a, b), (_, _, dof)) in p.iter().zip(&q).zip(&range) {
                let speed = (b - a).abs() * fps;
                assert!(
                    speed <= MAX_JOINT_SPEED,
                    "{name}: {dof} moves at {speed:.2} rad/s into frame {i}"
                );
            }
        }
        previous = Some(q);
    }
}

/// Checks 13 and 15 of `gestus analyze` on the whole body.
fn assert_body_checks(name: &str, body: &Value) {
    let pen = &body["self_penetration"];
    assert_eq!(
        pen["check"]["status"], "pass",
        "{name}: check 13: {}",
        pen["check"]["note"]
    );
    assert_eq!(pen["frames_inside"], 0, "{name}: {pen}");
    let speed = &body["joint_speed"];
    assert_eq!(
        speed["check"]["status"], "pass",
        "{name}: check 15: {} deg/s ({})",
        speed["check"]["value"], speed["check"]["note"]
    );
    let peak = speed["check"]["value"].as_f64().unwrap();
    assert!(
        peak > 10.0 && peak <= 1000.0,
        "{name}: joint speed peak {peak}"
    );
    // Check 14 is measured on every example (its band is not held yet, docs/analysis.md).
    let rise = body["shoulder_rise"]["check"]["value"].as_f64();
    assert!(
        rise.is_some_and(|r| r.is_finite()),
        "{name}: shoulder rise {rise:?}"
    );
}

#[test]
fn realized_examples_are_lifelike() {
    let dir = scratch_dir("lifelike-realize");
    let mut point_to_point = 0;
    let mut curved = 0;
    let mut with_corners = 0;
    for example in examples() {
        let name = example.file_name().unwrap().to_string_lossy().to_string();
        let clip = dir.join(name.replace(".xml", ".json"));
        realize(&example, &clip);
        let clip_json: Value =
            serde_json::from_str(&std::fs::read_to_string(&clip).unwrap()).unwrap();
        assert_joints_in_range(&name, &clip_json);
        let report = analyze(&clip);
        assert_body_checks(&name, &report["body"]);
        let tracks = report["tracks"].as_array().unwrap();
        let strokes: usize = tracks
            .iter()
            .map(|t| t["strokes"].as_array().unwrap().len())
            .sum();
        assert!(strokes > 0, "{name}: no wrist strokes");
        for track in tracks {
            let wrist = track["name"].as_str().unwrap();
            for (k, stroke) in track["strokes"].as_array().unwrap().iter().enumerate() {
                let at = format!(
                    "{name} {wrist} stroke {} ({:.3} s)",
                    k + 1,
                    stroke["start_time"].as_f64().unwrap()
                );
                let status = |id: u64| check(stroke, id)["status"].as_str().unwrap().to_string();
                let expect_pass = |id: u64| {
                    let c = check(stroke, id);
                    assert_eq!(
                        c["status"], "pass",
                        "{at}: check {id} {} = {} ({})",
                        c["name"], c["value"], c["note"]
                    );
                };
                if stroke["point_to_point"].as_bool().unwrap() {
                    point_to_point += 1;
                    for id in 1..=5 {
                        expect_pass(id);
                    }
                }
                // Where a check applies, it passes.
                for id in [6, 7, 8] {
                    if status(id) != "not_applicable" {
                        expect_pass(id);
                    }
                }
                if status(7) != "not_applicable" {
                    curved += 1;
                }
                if status(8) != "not_applicable" {
                    with_corners += 1;
                }
            }
        }
    }
    // The examples exercise every kind of check.
    assert!(
        point_to_point >= 20,
        "{point_to_point} point-to-point strokes"
    );
    assert!(curved >= 3, "{curved} curved strokes");
    assert!(with_corners >= 3, "{with_corners} strokes with corners");
}
