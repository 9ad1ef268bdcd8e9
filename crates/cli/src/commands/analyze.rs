//! `gestus analyze CLIP [--json]`: splits each wrist's motion into strokes and reports the
//! lifelikeness checks 1–9 of LIFELIKE.md per stroke, and checks 13–15 on the whole body
//! (self-penetration, shoulder rise, joint speed peaks), pass or fail, and the two arms'
//! phase lags and mirror error where both move together.
//! `gestus analyze CLIP --feedback FB.xml` checks instead that the clip keeps the
//! feedback's prediction (check 16, [`feedback`]).

mod feedback;

use std::path::{Path, PathBuf};

use gestus_analysis::{
    analyze_body, analyze_track, bimanual_timing_of_poses, format_body_report, format_report,
    BimanualReport, CheckOptions, SegmentOptions, TrackReport,
};
use gestus_clip::Clip;
use gestus_export::{read_clip, ExportError};
use nalgebra::Vector3;

use crate::failure::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// The clip to analyse: a .bvh or gestus .json file.
    clip: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    /// Joints whose tracks to analyse (H-Anim names, comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "l_wrist,r_wrist")]
    joints: Vec<String>,
    /// Check the clip against this BML feedback document (the file
    /// `gestus realize --feedback` wrote): no behaviour moves the body before
    /// its predicted start or after its end, strokes inside
    /// [strokeStart, strokeEnd] (LIFELIKE check 16); exit status 1 when any
    /// behaviour breaks its prediction.
    #[arg(long, value_name = "FB.xml")]
    feedback: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<(), Failure> {
    let clip = load_clip(&args.clip)?;
    if let Some(path) = &args.feedback {
        return feedback::run(&clip, &args.clip, path, args.json);
    }
    let tracks = joint_tracks(&clip, &args.joints, &args.clip)?;
    let mut reports: Vec<TrackReport> = Vec::new();
    for (name, positions) in &tracks {
        let r = analyze_track(
            name,
            positions,
            clip.fps,
            &SegmentOptions::default(),
            &CheckOptions::default(),
        )
        .map_err(|e| Failure::BadInput(format!("{}: {name}: {e}", args.clip.display())))?;
        reports.push(r);
    }
    let body = analyze_body(&clip.body, &clip.frames, clip.fps)
        .map_err(|e| Failure::BadInput(format!("{}: {e}", args.clip.display())))?;
    let bimanual = two_arms(&clip, &args.clip)?;
    if args.json {
        let doc = serde_json::json!({
            "clip": args.clip.display().to_string(),
            "fps": clip.fps,
            "frames": clip.len(),
            "passed": reports.iter().all(|r| r.passed()) && body.passed(),
            "tracks": reports,
            "body": body,
            "bimanual": bimanual,
        });
        let text = serde_json::to_string_pretty(&doc)
            .map_err(|e| Failure::Environment(format!("cannot write JSON: {e}")))?;
        println!("{text}");
    } else {
        println!(
            "{}: {} frames at {} fps",
            args.clip.display(),
            clip.len(),
            clip.fps
        );
        for r in &reports {
            print!("{}", format_report(r));
        }
        print!("{}", format_body_report(&body));
        print!("{}", format_bimanual(&bimanual));
    }
    Ok(())
}

/// The two wrists' phase pairs ([`bimanual_timing`]), mirrored in the plane
/// between the shoulders at rest. Reported, not part of `passed`: a clip
/// does not say which gestures are two-handed, and two one-handed gestures
/// that happen to overlap pair up too.
fn two_arms(clip: &Clip, path: &Path) -> Result<BimanualReport, Failure> {
    bimanual_timing_of_poses(
        &clip.body,
        &clip.frames,
        clip.fps,
        &SegmentOptions::default(),
    )
    .map_err(|e| Failure::BadInput(format!("{}: two arms: {e}", path.display())))
}

fn format_bimanual(r: &BimanualReport) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "two arms: {} phase(s) together  {:>4}  largest lag {:.2} frames  band {} (for two-handed gestures)",
        r.pairs.len(),
        r.status.label(),
        r.max_lag_frames,
        r.band
    );
    for p in &r.pairs {
        let _ = writeln!(
            out,
            "  {:.3}–{:.3} s (right)  onset lag {:+.1} ms  end lag {:+.1} ms  mirror error {:.1} mm",
            p.right.0,
            p.right.1,
            p.onset_lag * 1000.0,
            p.end_lag * 1000.0,
            p.mirror_error * 1000.0
        );
    }
    out
}

/// Reads a clip; bad files are input errors (exit 2), unreadable ones environment errors.
pub fn load_clip(path: &Path) -> Result<Clip, Failure> {
    read_clip(path).map_err(|e| match e {
        ExportError::Io { .. } => Failure::Environment(e.to_string()),
        _ => Failure::BadInput(e.to_string()),
    })
}

/// A joint's name and its world position at every frame.
pub type NamedTrack = (String, Vec<Vector3<f64>>);

/// World-position tracks of the named joints.
pub fn joint_tracks(
    clip: &Clip,
    joints: &[String],
    path: &Path,
) -> Result<Vec<NamedTrack>, Failure> {
    let mut out = Vec::new();
    for name in joints {
        let id = clip.body.joint_id(name).ok_or_else(|| {
            Failure::BadInput(format!(
                "{}: no joint named {name:?}; expected an H-Anim joint name such as l_wrist or r_wrist",
                path.display()
            ))
        })?;
        out.push((name.clone(), clip.joint_track(id)));
    }
    if clip.len() < 3 {
        return Err(Failure::BadInput(format!(
            "{}: the clip has {} frames; analysis needs at least 3",
            path.display(),
            clip.len()
        )));
    }
    Ok(out)
}
