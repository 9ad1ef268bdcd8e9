//! `gestus batch`: many inputs realized in parallel into one directory; a
//! broken input is reported with its place and the others are still done.

mod common;

use common::{example, gestus, scratch_dir};

#[test]
fn batch_realizes_every_good_file_reports_the_bad_one_and_exits_2() {
    let dir = scratch_dir("batch");
    let broken = dir.join("broken.xml");
    std::fs::write(
        &broken,
        "<bml id=\"b\">\n  <gesture id=\"g\" lexeme=\"BEAT\">\n</bml>\n",
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = gestus()
        .arg("batch")
        .arg(example("beats.xml"))
        .arg(&broken)
        .arg(example("point_while_speaking.xml"))
        .args([
            "--speech",
            "estimator",
            "--jobs",
            "2",
            "--fps",
            "30",
            "-o",
            "bvh,json",
        ])
        .arg("--out-dir")
        .arg(&out_dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    // The broken file is named with its line and column; the others are done.
    assert!(
        stderr.contains(&format!("error: {}:3:1", broken.display())),
        "{stderr}"
    );
    assert!(stderr.contains("1 of 3 file(s) failed"), "{stderr}");
    assert!(!out_dir.join("broken.bvh").exists());
    let mut frames = 0;
    for stem in ["beats", "point_while_speaking"] {
        let bvh = gestus_export::read_clip(&out_dir.join(format!("{stem}.bvh"))).unwrap();
        let json = gestus_export::read_clip(&out_dir.join(format!("{stem}.json"))).unwrap();
        assert_eq!(bvh.frames.len(), json.frames.len());
        assert_eq!(bvh.fps, 30.0);
        frames += bvh.frames.len();
    }
    // The summary: files, realized, frames, warnings, failures.
    let row = stdout
        .lines()
        .find(|l| l.starts_with("| 3 |"))
        .unwrap_or_else(|| panic!("no summary row in {stdout}"));
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    assert_eq!(cells[2], "2", "{row}");
    assert_eq!(cells[3], frames.to_string(), "{row}");
    assert_eq!(cells[4], "0", "{row}");
    assert_eq!(cells[5], "1", "{row}");
    // Not a terminal: one plain line per file.
    for k in 1..=3 {
        assert!(stderr.contains(&format!("[{k}/3]")), "{stderr}");
    }
}

#[test]
fn batch_succeeds_only_when_every_file_does() {
    let dir = scratch_dir("batch-ok");
    let out = gestus()
        .arg("batch")
        .arg(example("count_on_fingers.xml"))
        .args(["--speech", "estimator", "-o", "json", "--out-dir"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("count_on_fingers.json").exists());
}

#[test]
fn batch_refuses_inputs_that_would_write_the_same_outputs() {
    let dir = scratch_dir("batch-same");
    std::fs::create_dir_all(dir.join("a")).unwrap();
    std::fs::copy(example("beats.xml"), dir.join("a/beats.xml")).unwrap();
    let out = gestus()
        .arg("batch")
        .arg(example("beats.xml"))
        .arg(dir.join("a/beats.xml"))
        .args(["--speech", "estimator", "-o", "bvh", "--out-dir"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("would both write beats.*"), "{stderr}");
    assert!(!dir.join("out").exists(), "nothing written");
    let unknown = gestus()
        .args(["batch", "x.xml", "-o", "bvh,mp4", "--out-dir"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(unknown.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("-o mp4: unknown output format"));
}
