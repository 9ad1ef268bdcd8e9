//! Realizing into a sink frame by frame: the files written as the frames
//! come are the bytes of the whole clip written afterwards, and a sink
//! that fails stops the realization with a refusal.

use std::path::{Path, PathBuf};

use gestus_body::{Body, Pose};
use gestus_clip::ClipHead;
use gestus_export::{bvh, glb, json};
use gestus_pipeline::{FrameSink, Pipeline, Problem};
use gestus_speech::Estimator;

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    files.sort();
    assert!(files.len() >= 5, "{files:?}");
    files
}

/// The BVH, JSON and glTF encoders, writing into memory.
type Encoders = (
    bvh::FrameWriter<Vec<u8>>,
    json::FrameWriter<Vec<u8>, Vec<u8>>,
    glb::FrameWriter<Vec<u8>>,
);

/// The three encoders fed as frames come.
#[derive(Default)]
struct ThreeFiles {
    writers: Option<Encoders>,
    frames: usize,
}

impl FrameSink for ThreeFiles {
    fn begin(&mut self, head: &ClipHead<'_>) -> Result<(), String> {
        let e = |e: gestus_export::ExportError| e.to_string();
        self.writers = Some((
            bvh::FrameWriter::new(head, Vec::new()).map_err(e)?,
            json::FrameWriter::new(head, Vec::new(), Vec::new()).map_err(e)?,
            glb::FrameWriter::new(head, Vec::new()).map_err(e)?,
        ));
        Ok(())
    }

    fn frame(&mut self, pose: &Pose) -> Result<(), String> {
        let (b, j, g) = self.writers.as_mut().ok_or("no begin")?;
        b.frame(pose).map_err(|e| e.to_string())?;
        j.frame(pose).map_err(|e| e.to_string())?;
        g.frame(pose).map_err(|e| e.to_string())?;
        self.frames += 1;
        Ok(())
    }
}

/// The BVH, JSON and glTF files the sink was fed.
fn finish(sink: ThreeFiles) -> [Vec<u8>; 3] {
    let (b, j, g) = sink.writers.unwrap();
    let mut glb_bytes = Vec::new();
    g.finish(None, &mut glb_bytes).unwrap();
    [b.finish().unwrap(), j.finish().unwrap(), glb_bytes]
}

#[test]
fn frames_written_as_they_come_are_the_bytes_of_the_whole_clip() {
    let body = Body::default();
    let speech = Estimator::default();
    for fps in [30.0, 120.0] {
        let mut pipeline = Pipeline::new(&body, &speech);
        pipeline.fps = fps;
        for path in examples() {
            let name = path.display().to_string();
            let text = std::fs::read_to_string(&path).unwrap();
            let whole = pipeline.realize(&name, &text).unwrap();
            let clip = whole.clip.as_ref().unwrap();
            let mut sink = ThreeFiles::default();
            let streamed = pipeline.realize_into(&name, &text, &mut sink).unwrap();
            assert!(streamed.realization.clip.is_none());
            let rendered = streamed.rendered.unwrap();
            assert_eq!((rendered.frames, rendered.fps), (clip.len(), fps));
            assert_eq!(sink.frames, clip.len());
            assert_eq!(streamed.realization.feedback, whole.feedback, "{name}");
            assert_eq!(streamed.realization.warnings, whole.warnings, "{name}");
            let [b, j, g] = finish(sink);
            assert!(b == bvh::encode(clip).unwrap(), "{name} at {fps} fps: BVH");
            assert!(
                j == json::encode(clip).unwrap(),
                "{name} at {fps} fps: JSON"
            );
            assert!(g == glb::encode(clip).unwrap(), "{name} at {fps} fps: glb");
        }
    }
}

/// Takes `limit` frames, then fails.
struct FailsAfter {
    limit: usize,
    frames: usize,
}

impl FrameSink for FailsAfter {
    fn begin(&mut self, _: &ClipHead<'_>) -> Result<(), String> {
        Ok(())
    }
    fn frame(&mut self, _: &Pose) -> Result<(), String> {
        if self.frames == self.limit {
            return Err("out.bvh: no space left on device".into());
        }
        self.frames += 1;
        Ok(())
    }
}

#[test]
fn a_sink_that_fails_stops_the_realization_with_its_message() {
    let body = Body::default();
    let speech = Estimator::default();
    let pipeline = Pipeline::new(&body, &speech);
    let path = &examples()[0];
    let text = std::fs::read_to_string(path).unwrap();
    let mut sink = FailsAfter {
        limit: 10,
        frames: 0,
    };
    let refusal = pipeline
        .realize_into("in.xml", &text, &mut sink)
        .unwrap_err();
    assert_eq!(
        refusal.problem,
        Problem::Output("out.bvh: no space left on device".into())
    );
    assert!(!refusal.problem.is_input_error());
    assert_eq!(sink.frames, 10, "no frame is rendered after the failure");
}
