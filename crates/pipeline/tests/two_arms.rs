//! Two arms of one gesture keep one timing: on every MURML corpus utterance
//! with a two-handed gesture (a `<symmetrical>` or both arms in one
//! gesture) whose arms have their constraints at the same times, realized
//! at 60, 120 and 240 fps, both wrists' phases start and end within one
//! frame of each other, and the mirror-symmetric (`SymMS`) ones trace
//! mirror images. Where a wrist's goal is out of reach by more than a
//! centimetre the arm stops where the body does, not where the plan says
//! (docs/reach.md): such clips are measured and printed, not held to the
//! band. The corpus (`../shared/corpus` next to the
//! repository, or `GESTUS_CORPUS`) is not part of a clone: skipped when
//! absent.

use std::path::Path;

use gestus_analysis::{bimanual_timing_of_poses, SegmentOptions, Status};
use gestus_body::Body;
use gestus_motor::WarningKind;
use gestus_pipeline::{Pipeline, Utterance};
use gestus_plan::{ConstraintKind, Limbs, PlannedGesture, Side};
use gestus_speech::Estimator;

/// The windows of one arm's locations and movements (its phases), in time
/// order.
fn windows(g: &PlannedGesture, side: Side) -> Vec<(f64, f64)> {
    let mut w: Vec<(f64, f64)> = g
        .constraints_for(side)
        .filter(|c| {
            matches!(
                c.kind,
                ConstraintKind::HandLocation(_) | ConstraintKind::Movement(_)
            )
        })
        .map(|c| (c.window.start, c.window.end))
        .collect();
    w.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    w.dedup();
    w
}

#[test]
fn two_handed_corpus_gestures_keep_one_timing() {
    let corpus = std::env::var_os("GESTUS_CORPUS").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/corpus"),
        Into::into,
    );
    let dir = corpus.join("murml/utterances");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        println!("{} is absent; skipped", dir.display());
        return;
    };
    let mut files: Vec<_> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "us"))
        .collect();
    files.sort();
    let body = Body::default();
    let speech = Estimator::default();
    let mut checked = 0;
    // Largest lags (s) of the clips with a goal out of reach, summed.
    let (mut lag_as_written, mut lag_into_reach) = (0.0, 0.0);
    let mut failures = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        for fps in [60.0, 120.0, 240.0] {
            let mut pipeline = Pipeline::new(&body, &speech);
            pipeline.motion = false;
            let Ok(r) = pipeline.realize(&name, &text) else {
                failures.push(format!("{name} at {fps} fps: not realized"));
                continue;
            };
            let Utterance::Murml { plan } = &r.utterance else {
                panic!("{name} is a MURML utterance");
            };
            let two_handed: Vec<&PlannedGesture> = plan
                .gestures
                .iter()
                .filter(|g| matches!(g.limbs, Limbs::Both { .. }))
                .filter(|g| {
                    // Within a millisecond: the gestuary's layout may put
                    // the two arms' phase boundaries 0.1 ms apart.
                    let (l, r) = (windows(g, Side::Left), windows(g, Side::Right));
                    let same = l.len() == r.len()
                        && l.iter().zip(&r).all(|(a, b)| {
                            (a.0 - b.0).abs() < 1e-3 && (a.1 - b.1).abs() < 1e-3
                        });
                    if !same && fps == 60.0 {
                        println!(
                            "{name}: {} moves its arms at different times (left {:?}, right {:?}); not paired",
                            g.id,
                            windows(g, Side::Left),
                            windows(g, Side::Right)
                        );
                    }
                    same
                })
                .collect();
            if two_handed.is_empty() {
                break;
            }
            let (clip, warnings) = gestus_motor::render(plan, &body, fps).unwrap();
            let out_of_reach = warnings
                .iter()
                .filter(|w| w.kind == WarningKind::Unreachable && w.distance > 0.01)
                .map(|w| format!("{:.0} mm", w.distance * 1000.0))
                .collect::<Vec<_>>();
            let mirrored = two_handed.iter().all(|g| {
                matches!(g.limbs, Limbs::Both { symmetry: Some(s), .. }
                    if s.left_right && !s.top_bottom && !s.front_back)
            });
            let report =
                bimanual_timing_of_poses(&clip.body, &clip.frames, fps, &SegmentOptions::default())
                    .unwrap();
            println!(
                "{name} {fps} fps: {} phases together, largest lag {:.2} frames, mirror error up to {:.1} mm{}",
                report.pairs.len(),
                report.max_lag_frames,
                report.pairs.iter().map(|p| p.mirror_error).fold(0.0, f64::max) * 1000.0,
                if out_of_reach.is_empty() {
                    String::new()
                } else {
                    format!(" (out of reach: {}; not held to the band)", out_of_reach.join(", "))
                }
            );
            if !out_of_reach.is_empty() {
                // With the goals beyond reach moved onto it
                // (`MotorPlanSettings::goals_into_reach`) the arms keep the
                // plan's timing there: measured, and closer in time over all
                // such clips (not on each: 12 is a frame further apart at 60 fps).
                let settings = gestus_motor::MotorPlanSettings {
                    goals_into_reach: true,
                    ..Default::default()
                };
                let (queue, _) = gestus_motor::plan_programs(plan, &body, &settings).unwrap();
                let (clip, _) = queue.render(fps, plan.end_time()).unwrap();
                let into_reach = bimanual_timing_of_poses(
                    &clip.body,
                    &clip.frames,
                    fps,
                    &SegmentOptions::default(),
                )
                .unwrap();
                println!(
                    "{name} {fps} fps, goals moved into reach: largest lag {:.2} frames",
                    into_reach.max_lag_frames
                );
                lag_as_written += report.max_lag_frames / fps;
                lag_into_reach += into_reach.max_lag_frames / fps;
                continue;
            }
            checked += 1;
            if report.status != Status::Pass {
                failures.push(format!(
                    "{name} at {fps} fps: {:?}, largest lag {:.2} frames: {:?}",
                    report.status, report.max_lag_frames, report.pairs
                ));
            }
            if mirrored {
                let worst = report
                    .pairs
                    .iter()
                    .map(|p| p.mirror_error)
                    .fold(0.0, f64::max);
                if worst > 0.01 {
                    failures.push(format!(
                        "{name} at {fps} fps: mirror error {:.1} mm",
                        worst * 1000.0
                    ));
                }
            }
        }
    }
    println!(
        "out-of-reach clips, largest lags summed: {lag_as_written:.3} s as written, \
         {lag_into_reach:.3} s with the goals moved into reach"
    );
    assert!(
        lag_into_reach <= 0.5 * lag_as_written,
        "goals moved into reach: {lag_into_reach:.3} s of lag against {lag_as_written:.3} s"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    if !files.is_empty() {
        assert!(
            checked >= 12,
            "only {checked} two-handed clips held to the band"
        );
    }
}
