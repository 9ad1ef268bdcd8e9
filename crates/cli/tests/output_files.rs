//! How `gestus realize` writes its files: one file named twice is refused
//! before anything is written, links are written through, pipes and
//! standard output are written to directly.

mod common;

use common::{example, gestus, scratch_dir};

use std::path::Path;

#[test]
fn one_file_named_twice_is_refused_and_nothing_is_written() {
    let dir = scratch_dir("output-twice");
    let bvh = dir.join("a.bvh");
    let fb = dir.join("fb.xml");
    for args in [
        vec!["-o", bvh.to_str().unwrap(), "-o", bvh.to_str().unwrap()],
        vec![
            "-o",
            bvh.to_str().unwrap(),
            "--feedback",
            bvh.to_str().unwrap(),
        ],
        vec![
            "-o",
            bvh.to_str().unwrap(),
            "--feedback",
            fb.to_str().unwrap(),
            "-o",
            bvh.to_str().unwrap(),
        ],
    ] {
        let out = gestus()
            .arg("realize")
            .arg(example("beats.xml"))
            .args(&args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("a.bvh is given twice"), "{stderr}");
        assert!(!bvh.exists() && !fb.exists(), "{args:?} left a file");
    }
}

#[test]
fn a_symlink_stays_a_link_and_its_target_gets_the_output() {
    let dir = scratch_dir("output-link");
    let real = dir.join("real.bvh");
    std::fs::write(&real, "old").unwrap();
    let link = dir.join("link.bvh");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let out = gestus()
        .arg("realize")
        .arg(example("beats.xml"))
        .arg("-o")
        .arg(&link)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta = std::fs::symlink_metadata(&link).unwrap();
    assert!(meta.file_type().is_symlink(), "the link was replaced");
    assert!(std::fs::read_to_string(&real)
        .unwrap()
        .starts_with("HIERARCHY"));
}

#[test]
fn feedback_goes_to_standard_output_and_to_dev_stdout_without_replacing_it() {
    for target in ["-", "/dev/stdout"] {
        let out = gestus()
            .arg("realize")
            .arg(example("beats.xml"))
            .arg("--feedback")
            .arg(target)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{target}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8(out.stdout).unwrap();
        let doc =
            roxmltree::Document::parse(&stdout).expect("the feedback, and only it, on stdout");
        assert!(
            doc.descendants()
                .any(|n| n.tag_name().name() == "predictionFeedback"),
            "{target}"
        );
    }
    assert!(!Path::new("-").exists(), "no file named `-`");
}

#[test]
fn a_named_pipe_receives_the_output() {
    let dir = scratch_dir("output-fifo");
    let fifo = dir.join("feedback.xml");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let out = gestus()
        .arg("realize")
        .arg(example("beats.xml"))
        .arg("--feedback")
        .arg(&fifo)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(reader.join().unwrap().contains("predictionFeedback"));
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn a_file_that_fails_while_its_frames_stream_leaves_nothing_half_written() {
    let dir = scratch_dir("output-midway");
    let json = dir.join("clip.json");
    let bvh = dir.join("clip.bvh");
    let fb = dir.join("fb.xml");
    std::fs::write(&json, "the old clip").unwrap();
    // No file may grow past 64 KiB (bash counts 1024-byte blocks); with
    // SIGXFSZ ignored a write past it fails (EFBIG). The JSON clip of the
    // example is about 700 kB, so it fails after some hundred frames.
    let out = std::process::Command::new("bash")
        .arg("-c")
        .arg("trap '' XFSZ; ulimit -f 64; exec \"$@\"")
        .arg("bash")
        .arg(env!("CARGO_BIN_EXE_gestus"))
        .args(["realize", "--speech", "estimator"])
        .arg(example("beats.xml"))
        .arg("-o")
        .arg(&bvh)
        .arg("-o")
        .arg(&json)
        .arg("--feedback")
        .arg(&fb)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("clip.json") && stderr.contains("File too large"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&json).unwrap(), "the old clip");
    assert!(!bvh.exists() && !fb.exists(), "{stderr}");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["clip.json"], "no staging file is left");
}
