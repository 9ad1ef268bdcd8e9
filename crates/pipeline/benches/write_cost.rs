//! What writing a file costs beside realizing it: a 30 s utterance at
//! 60 fps (12 APPEND blocks, each a short speech with a gesture bound to a
//! word) is realized (read, plan, motor programs, render) with the frames
//! going nowhere, and realized with every frame written to a BVH, glTF or
//! JSON file as it is rendered, the way `gestus realize -o` writes (into a
//! temporary file, renamed into place). A file's cost is the difference of
//! the two. Runs alternate, so the ratios are side by side; medians of
//! wall time.
//!
//! `cargo bench -p gestus-pipeline --bench write_cost`

mod common;

use std::hint::black_box;
use std::time::Instant;

use common::{utterance, FileSink, NoSink};
use gestus_body::Body;
use gestus_export::Format;
use gestus_pipeline::Pipeline;
use gestus_speech::Estimator;

fn seconds(f: impl FnOnce()) -> f64 {
    let start = Instant::now();
    f();
    start.elapsed().as_secs_f64()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let body = Body::default();
    let speech = Estimator::default();
    let mut pipeline = Pipeline::new(&body, &speech);
    pipeline.fps = 60.0;
    let text = utterance(12);
    let streamed = pipeline
        .realize_into("bench.xml", &text, &mut NoSink)
        .expect("realized");
    let frames = streamed.rendered.expect("motion").frames;
    let dir = std::env::temp_dir().join(format!("gestus-write-cost-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let formats = [Format::Bvh, Format::Glb, Format::Json];
    let runs = 15;
    let mut realize = Vec::with_capacity(runs);
    let mut written: Vec<Vec<f64>> = vec![Vec::with_capacity(runs); formats.len()];
    let mut sizes = [0u64; 3];
    for _ in 0..runs {
        realize.push(seconds(|| {
            black_box(
                pipeline
                    .realize_into("bench.xml", black_box(&text), &mut NoSink)
                    .expect("realized"),
            );
        }));
        for (k, format) in formats.iter().enumerate() {
            let path = dir.join(format!("clip.{}", format.extension()));
            written[k].push(seconds(|| {
                let mut sink = FileSink::new(&path);
                black_box(
                    pipeline
                        .realize_into("bench.xml", black_box(&text), &mut sink)
                        .expect("realized"),
                );
                sink.finish();
            }));
            sizes[k] = std::fs::metadata(&path).map_or(0, |m| m.len());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    let realize = median(realize);
    println!(
        "30 s utterance, 12 APPEND blocks, {frames} frames at 60 fps ({} warnings); median of {runs} alternating runs",
        streamed.realization.warnings.len()
    );
    println!("| step | size | realize + write | write alone | write ÷ realize | target |");
    println!("|---|---:|---:|---:|---:|---:|");
    println!(
        "| realize (read, plan, motor, render) | - | {:.2} ms | - | - | - |",
        realize * 1e3
    );
    for (k, format) in formats.iter().enumerate() {
        let t = median(written[k].clone());
        let target = match format {
            Format::Json => "≤ 4",
            _ => "≤ 2",
        };
        println!(
            "| {} streamed as rendered | {:.0} kB | {:.2} ms | {:.2} ms | {:.2} | {target} |",
            format.extension(),
            sizes[k] as f64 / 1e3,
            t * 1e3,
            (t - realize) * 1e3,
            (t - realize) / realize
        );
    }
}
