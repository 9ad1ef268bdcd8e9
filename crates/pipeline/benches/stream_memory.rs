//! Peak memory against clip length, before and after the frames were
//! streamed to the files: utterances of 30, 120 and 600 s (APPEND blocks
//! of a short speech with a bound gesture, the estimator timing the
//! speech) realized at 60 fps to BVH, glTF and JSON at once, each run in a
//! process of its own, its peak resident set (VmHWM) read at the end.
//! "whole clip" is how the files were written before: the clip realized in
//! memory, then BVH and JSON streamed from it and the glTF file built in
//! memory; "streamed" writes every frame to the three files as it is
//! rendered (`Pipeline::realize_into`, as `gestus realize -o` does now).
//!
//! `cargo bench -p gestus-pipeline --bench stream_memory`

mod common;

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use common::{utterance, Fan, FileSink};
use gestus_body::Body;
use gestus_export::Format;
use gestus_pipeline::Pipeline;
use gestus_planner::limits::Limits;
use gestus_speech::Estimator;

/// Blocks of about 2.5 s: 30, 120 and 600 s of clip.
const LENGTHS: [usize; 3] = [12, 48, 240];
const CHILD: &str = "GESTUS_STREAM_MEMORY_CHILD";

/// The peak resident set of this process so far, kB (Linux).
fn peak_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        })
        .unwrap_or(0)
}

/// One run: realize `blocks` blocks to the three files in `dir`.
fn child(mode: &str, blocks: usize, dir: &Path) {
    let body = Body::default();
    let speech = Estimator::default();
    let mut pipeline = Pipeline::new(&body, &speech);
    pipeline.fps = 60.0;
    pipeline.limits = Limits::with_max_duration(1200.0);
    let text = utterance(blocks);
    let paths = [Format::Bvh, Format::Glb, Format::Json]
        .map(|f| dir.join(format!("clip.{}", f.extension())));
    let frames = match mode {
        "whole" => {
            let realized = pipeline.realize("bench.xml", &text).expect("realized");
            let clip = realized.clip.expect("a clip");
            for path in &paths {
                let partial = path.with_extension("partial");
                let format = Format::from_path(path).expect("a format");
                let file = std::fs::File::create(&partial).expect("create");
                match format {
                    // As before: the glTF file built in memory, then written.
                    Format::Glb => {
                        let bytes = gestus_export::glb::encode(&clip).expect("glb");
                        std::fs::write(&partial, bytes).expect("write");
                    }
                    _ => gestus_export::write(&clip, format, file).expect("write"),
                }
                std::fs::rename(&partial, path).expect("rename");
            }
            clip.len()
        }
        _ => {
            let mut fan = Fan(paths.iter().map(|p| FileSink::new(p)).collect());
            let streamed = pipeline
                .realize_into("bench.xml", &text, &mut fan)
                .expect("realized");
            fan.finish();
            streamed.rendered.expect("motion").frames
        }
    };
    let bytes: u64 = paths
        .iter()
        .map(|p| std::fs::metadata(p).map_or(0, |m| m.len()))
        .sum();
    println!("{} {frames} {bytes}", peak_kb());
}

fn main() {
    if let Ok(spec) = std::env::var(CHILD) {
        let (mode, rest) = spec.split_once(' ').expect("mode blocks dir");
        let (blocks, dir) = rest.split_once(' ').expect("blocks dir");
        child(mode, blocks.parse().expect("blocks"), Path::new(dir));
        return;
    }
    let exe = std::env::current_exe().expect("this bench");
    let dir = std::env::temp_dir().join(format!("gestus-stream-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    println!("| clip | frames (60 fps) | files (bvh + glb + json) | peak RSS (MiB), whole clip | peak RSS (MiB), streamed | time, whole clip | time, streamed |");
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    for blocks in LENGTHS {
        let mut row = Vec::new();
        let mut frames = 0;
        let mut bytes = 0;
        for mode in ["whole", "streamed"] {
            let start = Instant::now();
            let out = Command::new(&exe)
                .env(CHILD, format!("{mode} {blocks} {}", dir.display()))
                .output()
                .expect("the bench runs itself");
            let seconds = start.elapsed().as_secs_f64();
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let line = String::from_utf8_lossy(&out.stdout);
            let fields: Vec<u64> = line
                .split_whitespace()
                .map(|f| f.parse().expect("numbers"))
                .collect();
            frames = fields[1];
            bytes = fields[2];
            row.push((fields[0], seconds));
        }
        println!(
            "| {:.0} s | {frames} | {:.1} MB | {:.1} | {:.1} | {:.2} s | {:.2} s |",
            (frames.saturating_sub(1)) as f64 / 60.0,
            bytes as f64 / 1e6,
            row[0].0 as f64 / 1024.0,
            row[1].0 as f64 / 1024.0,
            row[0].1,
            row[1].1
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
