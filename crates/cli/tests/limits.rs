//! The caps a user can see: a text over one is refused with exit status 2,
//! file, line and column, and nothing is written.

mod common;

use common::{gestus, scratch_dir, write_input};

const HEADER: &str = "<bml xmlns=\"http://www.bml-initiative.org/bml/bml-1.0\" id=\"b\">\n";

#[test]
fn a_timeline_past_the_cap_is_refused_at_the_behaviour() {
    let dir = scratch_dir("limits-timeline");
    let input = write_input(
        &dir,
        "nod.xml",
        &format!("{HEADER}<head id=\"n\" lexeme=\"NOD\" end=\"65536\"/>\n</bml>\n"),
    );
    let out = dir.join("nod.bvh");
    let run = gestus()
        .args(["realize", "--speech", "estimator"])
        .arg(&input)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains(&format!(
            "{}:2:1: <head id=\"n\"> would end at 65536.0 s, past the timeline limit of 600 s (--max-duration raises it)",
            input.display()
        )),
        "{stderr}"
    );
    assert!(!out.exists());
    // Raised, the prediction alone (no motion) is made.
    let fb = dir.join("fb.xml");
    let run = gestus()
        .args([
            "realize",
            "--speech",
            "estimator",
            "--max-duration",
            "70000",
        ])
        .arg(&input)
        .arg("--feedback")
        .arg(&fb)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(std::fs::read_to_string(&fb)
        .unwrap()
        .contains("end=\"65536\""));
    let bad = gestus()
        .args(["realize", "--max-duration", "-1"])
        .arg(&input)
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn too_many_behaviours_or_frames_are_refused() {
    let dir = scratch_dir("limits-count");
    let beats: String = (0..10_001)
        .map(|i| format!("<gesture id=\"g{i}\" lexeme=\"BEAT\"/>\n"))
        .collect();
    let input = write_input(&dir, "beats.xml", &format!("{HEADER}{beats}</bml>\n"));
    let run = gestus()
        .args(["realize", "--speech", "estimator", "--feedback", "-"])
        .arg(&input)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains(&format!(
            "{}:10002:1: <gesture id=\"g10000\"> is behaviour 10001; a document may have at most 10000",
            input.display()
        )),
        "{stderr}"
    );
    assert!(run.stdout.is_empty());
    // A short nod at a frame rate that would make more frames than a
    // 600 s timeline has at 240 fps.
    let nod = write_input(
        &dir,
        "nod.xml",
        &format!("{HEADER}<head id=\"n\" lexeme=\"NOD\"/>\n</bml>\n"),
    );
    let run = gestus()
        .args(["realize", "--speech", "estimator", "--fps", "1e6", "-o"])
        .arg(dir.join("nod.bvh"))
        .arg(&nod)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("fps would be") && stderr.contains("a render may have at most 144001"),
        "{stderr}"
    );
}
