//! `gestus realize` as a user runs it: the examples, feedback, bad input.

mod common;

use common::{example, gestus, scratch_dir};

#[test]
fn every_example_realizes_without_warnings_and_its_feedback_reads_back() {
    let dir = scratch_dir("examples");
    for name in [
        "point_while_speaking.xml",
        "count_on_fingers.xml",
        "round_object.xml",
        "beats.xml",
        "two_handed_symmetric.xml",
    ] {
        let fb = dir.join(format!("{name}.fb.xml"));
        let out = gestus()
            .arg("realize")
            .arg(example(name))
            .arg("--feedback")
            .arg(&fb)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{name}: {stderr}");
        assert!(!stderr.contains("warning:"), "{name}: {stderr}");
        let text = std::fs::read_to_string(&fb).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let predictions = doc
            .descendants()
            .filter(|n| n.has_tag_name("predictionFeedback"))
            .count();
        assert!(predictions >= 1, "{name}: {text}");
        assert_eq!(
            doc.descendants()
                .filter(|n| n.has_tag_name("warningFeedback"))
                .count(),
            0,
            "{name}"
        );
        // Every behaviour carries all seven sync points.
        for b in doc
            .descendants()
            .filter(|n| n.is_element() && n.attribute("stroke").is_some())
        {
            for s in [
                "start",
                "ready",
                "strokeStart",
                "stroke",
                "strokeEnd",
                "relax",
                "end",
            ] {
                let v: f64 = b.attribute(s).unwrap().parse().unwrap();
                assert!(v.is_finite() && v >= 0.0, "{name}: {s}");
            }
        }
    }
}

#[test]
fn the_pointing_stroke_lands_on_its_word() {
    let dir = scratch_dir("point");
    let fb = dir.join("fb.xml");
    let out = gestus()
        .arg("realize")
        .arg(example("point_while_speaking.xml"))
        .arg("--feedback")
        .arg(&fb)
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(&fb).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let tm1: f64 = doc
        .descendants()
        .find(|n| n.has_tag_name("sync") && n.attribute("id") == Some("tm1"))
        .unwrap()
        .attribute("time")
        .unwrap()
        .parse()
        .unwrap();
    let pointing = doc
        .descendants()
        .find(|n| n.has_tag_name("pointing"))
        .unwrap();
    let stroke: f64 = pointing.attribute("stroke").unwrap().parse().unwrap();
    assert!((stroke - tm1).abs() < 1e-3, "{stroke} vs {tm1}");
    // The picture hangs on the agent's left.
    assert_eq!(pointing.attribute("mode"), Some("LEFT_HAND"));
}

#[test]
fn problems_are_warnings_with_positions_and_the_rest_plays() {
    let dir = scratch_dir("warn");
    let input = dir.join("in.xml");
    std::fs::write(
        &input,
        "<bml xmlns=\"http://www.bml-initiative.org/bml/bml-1.0\" id=\"b\">\n  <head id=\"n\" lexeme=\"NOD\" start=\"2\" end=\"0\"/>\n  <faceLexeme id=\"f\" lexeme=\"SMILE\"/>\n  <head id=\"ok\" lexeme=\"SHAKE\"/>\n</bml>\n",
    )
    .unwrap();
    let fb = dir.join("fb.xml");
    let out = gestus()
        .arg("realize")
        .arg(&input)
        .arg("--feedback")
        .arg(&fb)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("IMPOSSIBLE_TO_SCHEDULE [b:n]") && stderr.contains("in.xml:2:3:"),
        "{stderr}"
    );
    assert!(
        stderr.contains("BEHAVIOR_TYPE_NOT_SUPPORTED [b:f]") && stderr.contains("in.xml:3:3:"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(&fb).unwrap();
    assert!(text.contains("<head id=\"b:ok\""), "{text}");
    assert!(!text.contains("id=\"b:n\" lexeme"), "{text}");
}

#[test]
fn malformed_input_exits_2_with_a_position_and_writes_nothing() {
    let dir = scratch_dir("bad");
    let input = dir.join("bad.xml");
    std::fs::write(
        &input,
        "<bml id=\"b\">\n<speech id=\"s\"><text>x</text></speech>\n</speech>\n</bml>\n",
    )
    .unwrap();
    let fb = dir.join("fb.xml");
    let out = gestus()
        .arg("realize")
        .arg(&input)
        .arg("--feedback")
        .arg(&fb)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("bad.xml:3:1: malformed XML"), "{stderr}");
    assert!(!fb.exists());
    // A scene file with an error names its line and column too.
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, "[points]\nbox = [1, 2]\n").unwrap();
    let out = gestus()
        .arg("realize")
        .arg(example("beats.xml"))
        .arg("--scene")
        .arg(&scene)
        .arg("--feedback")
        .arg(&fb)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("scene.toml:2:7"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!fb.exists());
}

#[test]
fn a_scene_file_names_the_targets() {
    let dir = scratch_dir("scene");
    let scene = dir.join("scene.json");
    std::fs::write(&scene, "{\"points\": {\"picture\": [-0.8, 1.5, 2.0]}}").unwrap();
    let fb = dir.join("fb.xml");
    let out = gestus()
        .arg("realize")
        .arg(example("point_while_speaking.xml"))
        .arg("--scene")
        .arg(&scene)
        .arg("--feedback")
        .arg(&fb)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Now the picture is on the agent's right.
    assert!(std::fs::read_to_string(&fb)
        .unwrap()
        .contains("mode=\"RIGHT_HAND\""));
}

#[test]
fn realize_writes_the_animation_the_plan_asks_for() {
    let dir = scratch_dir("clip");
    let json = dir.join("beats.json");
    let bvh = dir.join("beats.bvh");
    let fb = dir.join("fb.xml");
    let out = gestus()
        .arg("realize")
        .arg(example("beats.xml"))
        .args(["--fps", "30", "-o"])
        .arg(&json)
        .arg("-o")
        .arg(&bvh)
        .arg("--feedback")
        .arg(&fb)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let clip: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert!(clip.is_object());
    assert!(std::fs::read_to_string(&bvh)
        .unwrap()
        .starts_with("HIERARCHY"));
    // The clip lasts at least until the last block ends.
    let text = std::fs::read_to_string(&fb).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let end: f64 = doc
        .descendants()
        .filter(|n| n.has_tag_name("bml"))
        .filter_map(|n| n.attribute("globalEnd")?.parse().ok())
        .fold(0.0, f64::max);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let line = stderr.lines().find(|l| l.contains("beats.json")).unwrap();
    let seconds: f64 = line
        .rsplit(", ")
        .next()
        .unwrap()
        .trim_end_matches(" s)")
        .parse()
        .unwrap();
    assert!(seconds + 1.0 / 30.0 >= end, "{line} vs {end}");
}

#[test]
fn a_bad_output_name_writes_nothing() {
    let dir = scratch_dir("badout");
    let good = dir.join("ok.json");
    let bad = dir.join("clip.avi");
    let fb = dir.join("fb.xml");
    let out = gestus()
        .arg("realize")
        .arg(example("beats.xml"))
        .arg("-o")
        .arg(&good)
        .arg("-o")
        .arg(&bad)
        .arg("--feedback")
        .arg(&fb)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!good.exists() && !bad.exists() && !fb.exists());
}

#[test]
fn a_murml_utterance_is_realized_with_its_own_timing() {
    let dir = scratch_dir("murml");
    let input = dir.join("stairs.us");
    std::fs::write(
        &input,
        r#"<?xml version="1.0" standalone="no"?>
<!DOCTYPE definition SYSTEM "./utterances.dtd">
<definition><utterance><behaviorspec id="b1">
  <gesture id="stairs" scope="hand">
    <timing onset="1.0" end="2.0"/>
    <constraints>
      <parallel>
        <static scope="right_arm" slot="HandShape" value="BSflat"/>
        <dynamic scope="right_arm" slot="HandLocation">
          <dynamicElement type="linear">
            <value type="start" name="LocStomach LocCenterRight LocNorm"/>
            <value type="end" name="LocChest LocCenterRight LocNorm"/>
          </dynamicElement>
        </dynamic>
      </parallel>
    </constraints>
  </gesture>
</behaviorspec></utterance></definition>"#,
    )
    .unwrap();
    let clip = dir.join("stairs.json");
    let fb = dir.join("fb.xml");
    let out = gestus()
        .arg("realize")
        .arg(&input)
        .arg("-o")
        .arg(&clip)
        .arg("--feedback")
        .arg(&fb)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("planned a MURML utterance: 1 gesture(s)"),
        "{stderr}"
    );
    assert!(clip.exists());
    roxmltree::Document::parse(&std::fs::read_to_string(&fb).unwrap()).unwrap();
    // A MURML lexicon is not something to realize.
    let lexicon = dir.join("lex.xml");
    std::fs::write(&lexicon, "<gestures><gesture id=\"g\"><constraints><static slot=\"HandShape\" value=\"BSflat\"/></constraints></gesture></gestures>").unwrap();
    let out = gestus().arg("realize").arg(&lexicon).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not an utterance"));
}

#[test]
fn seed_makes_repeated_beats_vary_reproducibly() {
    let dir = scratch_dir("seed");
    let run = |seed: &str, out: &str| {
        let path = dir.join(out);
        let o = gestus()
            .arg("realize")
            .arg(example("beats.xml"))
            .args(["--seed", seed, "--fps", "30", "-o"])
            .arg(&path)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(&path).unwrap()
    };
    let a = run("3", "a.json");
    assert_eq!(a, run("3", "b.json"), "the same seed, the same clip");
    assert_ne!(a, run("4", "c.json"), "another seed, other repeats");
}

#[test]
fn a_murml_utterance_binds_its_parameters_and_a_wrong_name_exits_2() {
    let dir = scratch_dir("murml-params");
    let text = |name: &str| {
        format!(
            r#"<?xml version="1.0" standalone="no"?>
<!DOCTYPE definition SYSTEM "./utterances.dtd">
<definition><utterance><behaviorspec id="there">
  <gesture id="point_there" scope="hand">
    <function name="refer_to_loc">
      <param name="{name}" value="LocShoulder LocCenterRight LocFar"/>
    </function>
    <timing onset="1.0" end="1.8"/>
    <constraints>
      <parallel>
        <static slot="HandShape" value="BSifinger"/>
        <static slot="HandLocation" value="LocChest LocCenterRight LocNorm"/>
        <static slot="ExtFingerOrientation" value="$refloc" mode="pointTo"/>
      </parallel>
    </constraints>
  </gesture>
</behaviorspec></utterance></definition>"#
        )
    };
    let good = dir.join("there.us");
    std::fs::write(&good, text("refloc")).unwrap();
    let clip = dir.join("there.json");
    let out = gestus()
        .arg("realize")
        .arg(&good)
        .arg("-o")
        .arg(&clip)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("not bound"), "{stderr}");
    assert!(clip.exists());

    let bad = dir.join("wrong.us");
    std::fs::write(&bad, text("refdir")).unwrap();
    let clip = dir.join("wrong.json");
    let out = gestus()
        .arg("realize")
        .arg(&bad)
        .arg("-o")
        .arg(&clip)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("wrong.us:6:20: parameter `refdir` binds no variable of gesture `point_there`: it uses $refloc"),
        "{stderr}"
    );
    assert!(!clip.exists(), "nothing half-written");
}
