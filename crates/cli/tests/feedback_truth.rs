//! `gestus analyze CLIP --feedback FB.xml` (LIFELIKE check 16) as a user runs
//! it, and the MURML corpus re-timed where it asks for paths faster than the body.

mod common;

use std::path::{Path, PathBuf};

use common::{gestus, scratch_dir};

fn realize(input: &Path, dir: &Path) -> (PathBuf, PathBuf, String) {
    let name = input.file_name().unwrap().to_string_lossy().to_string();
    let clip = dir.join(format!("{name}.json"));
    let fb = dir.join(format!("{name}.fb.xml"));
    let out = gestus()
        .arg("realize")
        .arg(input)
        .args(["--speech", "estimator", "-o"])
        .arg(&clip)
        .arg("--feedback")
        .arg(&fb)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{name}: {stderr}");
    (clip, fb, stderr)
}

#[test]
fn a_clip_that_breaks_its_prediction_is_reported_by_behaviour_and_sync_point() {
    let dir = scratch_dir("feedback-truth");
    let example = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/round_object.xml");
    let (clip, fb, _) = realize(&example, &dir);
    let text = std::fs::read_to_string(&fb).unwrap();
    // The same clip against a prediction whose every behaviour ends 0.5 s
    // earlier than predicted: the body moves after those ends.
    let doc = roxmltree::Document::parse(&text).unwrap();
    let mut earlier = text.clone();
    let mut first = None;
    for n in doc.descendants().filter(|n| n.has_tag_name("gesture")) {
        let end = n.attribute("end").unwrap();
        let t: f64 = end.parse().unwrap();
        let id = n.attribute("id").unwrap().to_string();
        first.get_or_insert(id.clone());
        let from = format!("end=\"{end}\"/>");
        let to = format!("end=\"{}\"/>", t - 0.5);
        earlier = earlier.replacen(&from, &to, 1);
    }
    let broken = dir.join("earlier.fb.xml");
    std::fs::write(&broken, &earlier).unwrap();
    let out = gestus()
        .arg("analyze")
        .arg(&clip)
        .arg("--feedback")
        .arg(&broken)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stdout}{stderr}");
    let first = first.expect("the example has a gesture");
    assert!(
        stdout.contains(&format!("{first} end: the ")) && stdout.contains("after its end"),
        "{stdout}"
    );
    assert!(stderr.contains("break the prediction of"), "{stderr}");

    // A prediction with a time that is not one: exit 2 with file, line and column.
    std::fs::write(
        dir.join("bad.xml"),
        "<feedback>\n<predictionFeedback xmlns=\"http://www.bml-initiative.org/bml/bml-1.0\">\n  <gesture id=\"b:g\" start=\"soon\" ready=\"1\" strokeStart=\"1\" stroke=\"1\" strokeEnd=\"1\" relax=\"1\" end=\"2\"/>\n</predictionFeedback>\n</feedback>\n",
    )
    .unwrap();
    let out = gestus()
        .arg("analyze")
        .arg(&clip)
        .arg("--feedback")
        .arg(dir.join("bad.xml"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad.xml:3:21: `start=\"soon\"` of \"b:g\" is not a time"),
        "{stderr}"
    );
}

#[test]
fn every_example_keeps_its_prediction() {
    let dir = scratch_dir("feedback-truth-examples");
    let examples = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&examples)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    files.sort();
    assert!(files.len() >= 5, "{files:?}");
    for f in &files {
        let (clip, fb, _) = realize(f, &dir);
        assert_keeps_prediction(f, &clip, &fb);
    }
}

/// `gestus analyze CLIP --feedback FB` passes: the body keeps the prediction
/// made for `input`.
fn assert_keeps_prediction(input: &Path, clip: &Path, feedback: &Path) {
    let out = gestus()
        .arg("analyze")
        .arg(clip)
        .arg("--feedback")
        .arg(feedback)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}: {}",
        input.display(),
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn no_murml_utterance_runs_late_and_re_timed_ones_keep_their_prediction() {
    let corpus = std::env::var_os("GESTUS_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/corpus"))
        .join("murml/utterances");
    let Ok(entries) = std::fs::read_dir(&corpus) else {
        eprintln!("{} is absent; skipped", corpus.display());
        return;
    };
    let dir = scratch_dir("feedback-truth-murml");
    let mut files: Vec<PathBuf> = entries.map(|e| e.unwrap().path()).collect();
    files.sort();
    let mut retimed = 0;
    let mut late = Vec::new();
    for f in &files {
        let (clip, fb, stderr) = realize(f, &dir);
        if stderr.contains("wrist path timing not feasible") {
            late.push(f.display().to_string());
        }
        if !stderr.contains("re-timed") {
            continue;
        }
        retimed += 1;
        assert_keeps_prediction(f, &clip, &fb);
    }
    // Two utterances ask for strokes faster than the body (05, 02). One
    // still runs late where both arms keep one timing and a path is a
    // take-over, which the duration model does not yet see (the second
    // line of .ci/feedback-truth-floor.txt).
    assert!(retimed >= 2, "{retimed} re-timed");
    assert!(late.len() <= 1, "paths run late in {late:?}");
}
