//! The tables of one run, printed.

use crate::end_to_end;
use crate::gestus_rows::{run_gestus, GestusMode, IkRow, RowSpec};
use crate::k_rows::{check_same_chain, run_k};
use crate::problems::{far_problems, near_problems};
use crate::settings::{
    ANGLE_TOLERANCE, POSITION_TOLERANCE, PRODUCTION_ANGLE_TOLERANCE, PRODUCTION_COMFORT_DT,
    PRODUCTION_POSITION_TOLERANCE, REPEATS, TARGETS,
};
use crate::throughput::throughput;
use gestus_body::{Body, Side as BodySide};
use gestus_motor::{Arm7, Arm9, ArmIk, ForceLaw};

/// The usage text of the bench binary.
pub const USAGE: &str = "\
gestus-motor-bench: IK of gestus against the k crate, and whole-body render throughput

Usage: gestus-motor-bench [--help]

Prints one run's tables (Markdown) to stdout: IK rows that pair like with
like (one descent against one descent, the same restart postures for both,
gestus's production settings against k at the same tolerances on the same
9-DOF chain), the speed ratios computed from those rows, then agent-frames
per second rendering a 10 s two-arm sequence at 120 and 60 fps, and on a
30 s BML utterance the motor stage alone beside realizing it to a .bvh and
a .glb file (alternating rounds). The IK rows
are timed in 3 interleaved rounds and each row's fastest round counts, for
every solver alike. Takes about half a minute on one core; build with
--release.";

fn k_ratio(rows: &[IkRow], set: &str, posture: &str, gestus: &str) -> Option<(f64, f64, f64)> {
    let g = rows
        .iter()
        .find(|r| r.set == set && r.posture == posture && r.solver.starts_with(gestus))?;
    let k = rows
        .iter()
        .filter(|r| r.set == set && r.posture == posture && r.solver.starts_with("k "))
        .min_by(|a, b| a.micros_per_solve.total_cmp(&b.micros_per_solve))?;
    Some((
        k.micros_per_solve / g.micros_per_solve,
        g.micros_per_solve,
        k.micros_per_solve,
    ))
}

/// Run everything and print the tables.
pub fn run() {
    let body = Body::default();
    let arm7 = match Arm7::new(&body, BodySide::Right) {
        Ok(a) => a,
        Err(e) => panic!("the default body has a right arm: {e}"),
    };
    let arm9 = match Arm9::new(&body, BodySide::Right) {
        Ok(a) => a,
        Err(e) => panic!("the default body has a right arm: {e}"),
    };
    let rest = body.rest_pose();
    let base7 = arm7.base(&body, &rest);
    let base9 = arm9.base(&body, &rest);
    let mut ik = ArmIk::new(arm7.clone());
    ik.settings.position_tolerance = POSITION_TOLERANCE;
    ik.settings.angle_tolerance = ANGLE_TOLERANCE;
    let mut spring = ik.clone();
    spring.settings.force = ForceLaw::Spring;
    spring.settings.max_iterations = 20_000;
    // What `gestus realize` tracks with: the 9-DOF arm, default settings.
    let production = ArmIk::new(arm9.clone());
    assert_eq!(
        (
            production.settings.position_tolerance,
            production.settings.angle_tolerance
        ),
        (PRODUCTION_POSITION_TOLERANCE, PRODUCTION_ANGLE_TOLERANCE),
        "the production tolerances moved; update the bench"
    );
    check_same_chain(&ik, &base7);
    check_same_chain(&production, &base9);
    let near = near_problems(&ik, &base7, TARGETS);
    let far = far_problems(&ik, &base7, TARGETS);
    let near9 = near_problems(&production, &base9, TARGETS);
    let loose = |set, posture| RowSpec {
        set,
        posture,
        position_tolerance: POSITION_TOLERANCE,
        angle_tolerance: ANGLE_TOLERANCE,
    };
    // Warm caches and clocks before anything is timed.
    let _ = run_gestus(
        &ik,
        &base7,
        &far[..200],
        GestusMode::Global,
        "warm-up",
        loose("warm-up", "warm-up"),
    );
    let _ = run_k(
        &arm7,
        &base7,
        &far[..100],
        1.0,
        100,
        false,
        loose("warm-up", "warm-up"),
    );
    let single = GestusMode::Single { comfort_dt: 0.0 };
    let ik_rows = || {
        let mut rows = Vec::new();
        for (set, problems) in [("near pose", &near), ("random, from rest", &far)] {
            let one = loose(set, "one descent");
            rows.push(run_gestus(
                &ik,
                &base7,
                problems,
                single,
                "gestus eq. (1), compliant force",
                one,
            ));
            rows.push(run_gestus(
                &spring,
                &base7,
                problems,
                single,
                "gestus eq. (1), pure transpose + Buss step",
                one,
            ));
            rows.push(run_k(&arm7, &base7, problems, 0.5, 100, false, one));
            rows.push(run_k(&arm7, &base7, problems, 1.0, 100, false, one));
            let again = loose(set, "restarts");
            rows.push(run_gestus(
                &ik,
                &base7,
                problems,
                GestusMode::Global,
                "gestus eq. (1), compliant force",
                again,
            ));
            rows.push(run_k(&arm7, &base7, problems, 1.0, 100, true, again));
        }
        let prod = RowSpec {
            set: "near pose, 9 DOF",
            posture: "production",
            position_tolerance: PRODUCTION_POSITION_TOLERANCE,
            angle_tolerance: PRODUCTION_ANGLE_TOLERANCE,
        };
        rows.push(run_gestus(
            &production,
            &base9,
            &near9,
            GestusMode::Single {
                comfort_dt: PRODUCTION_COMFORT_DT,
            },
            "gestus as `realize` tracks (comfort step 1/60 s)",
            prod,
        ));
        rows.push(run_k(&arm9, &base9, &near9, 1.0, 100, false, prod));
        rows
    };
    // The solutions are deterministic, so the rounds differ in time only.
    let mut rows = ik_rows();
    for _ in 1..REPEATS {
        for (best, row) in rows.iter_mut().zip(ik_rows()) {
            if row.micros_per_solve < best.micros_per_solve {
                *best = row;
            }
        }
    }
    println!(
        "IK, right arm, position + orientation (the whole wrist frame), {TARGETS} targets per set, fastest of {REPEATS} interleaved rounds for every solver; 7-DOF shoulder→wrist at {:.1} mm / {:.1}°, production rows on the 9-DOF arm (clavicle + 7) at {} m / {} rad",
        POSITION_TOLERANCE * 1e3,
        ANGLE_TOLERANCE.to_degrees(),
        PRODUCTION_POSITION_TOLERANCE,
        PRODUCTION_ANGLE_TOLERANCE,
    );
    println!();
    println!("| set | starts | solver | µs/solve | success | mean / max position error (mm) | mean / max angle error (°) | limit violations | iterations |");
    println!("|---|---|---|---:|---:|---|---|---:|---:|");
    for r in &rows {
        println!(
            "| {} | {} | {} | {:.2} | {:.1} % | {:.4} / {:.4} | {:.4} / {:.4} | {} | {} |",
            r.set,
            r.posture,
            r.solver,
            r.micros_per_solve,
            100.0 * r.success,
            r.mean_position_mm,
            r.max_position_mm,
            r.mean_angle_deg,
            r.max_angle_deg,
            r.limit_violations,
            r.iterations.map_or("—".to_string(), |i| format!("{i:.1}"))
        );
    }
    println!();
    println!(
        "(errors over the solves that succeeded; success = both errors within the row's tolerance)"
    );
    println!();
    println!("Speed ratios from the rows above (the faster k setting of each pair against gestus's compliant force):");
    println!();
    println!("| set | starts | gestus µs/solve | k µs/solve | k / gestus |");
    println!("|---|---|---:|---:|---:|");
    for (set, posture) in [
        ("near pose", "one descent"),
        ("near pose", "restarts"),
        ("random, from rest", "one descent"),
        ("random, from rest", "restarts"),
        ("near pose, 9 DOF", "production"),
    ] {
        if let Some((ratio, g, k)) = k_ratio(&rows, set, posture, "gestus eq. (1), compliant")
            .or_else(|| k_ratio(&rows, set, posture, "gestus as"))
        {
            println!("| {set} | {posture} | {g:.2} | {k:.2} | {ratio:.1}× |");
        }
    }
    println!();
    println!("Whole-body throughput: a 10 s two-arm sequence with hand shapes (5 gestures, take-overs, a nod), planning + program formation + IK every frame + clip, one core, 15 renders each");
    println!();
    println!("| frame rate | frames per render | agent-frames/s (fastest) | agent-frames/s (median) | µs per agent-frame (fastest) | warnings |");
    println!("|---:|---:|---:|---:|---:|---:|");
    for fps in [120.0, 60.0] {
        let t = throughput(&body, fps, 15);
        println!(
            "| {fps} fps | {} | {:.0} | {:.0} | {:.2} | {} |",
            t.frames_per_render,
            t.best,
            t.median,
            1e6 / t.best,
            t.warnings
        );
    }
    println!();
    let rounds = 9;
    let formats = [gestus_export::Format::Bvh, gestus_export::Format::Glb];
    let (frames, rows) = end_to_end::end_to_end(&body, 60.0, rounds, &formats);
    println!("End to end: a 30 s BML utterance (12 APPEND blocks, a speech with a gesture bound to a word each; speech timed by the estimator), {frames} frames at 60 fps, {rounds} alternating rounds");
    println!();
    println!(
        "| what | agent-frames/s (fastest) | agent-frames/s (median) | ÷ motor stage (median) |"
    );
    println!("|---|---:|---:|---:|");
    let motor = rows.first().map_or(f64::NAN, |r| r.median);
    for r in &rows {
        println!(
            "| {} | {:.0} | {:.0} | {:.2} |",
            r.what,
            r.best,
            r.median,
            r.median / motor
        );
    }
}
