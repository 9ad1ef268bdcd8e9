//! What the pipeline's benches share: the utterance they realize and a
//! sink that writes the frames to files as `gestus realize` does.
#![allow(dead_code)]

use std::fs::File;
use std::path::{Path, PathBuf};

use gestus_body::Pose;
use gestus_clip::ClipHead;
use gestus_export::{bvh, glb, json, Format};
use gestus_pipeline::FrameSink;

/// Gestures of the blocks, one per block in turn: beats, deixis, iconics.
const GESTURES: [&str; 6] = [
    "beat",
    "point_at",
    "size_large",
    "beat_palm_up",
    "present_idea",
    "offer",
];

/// `blocks` APPEND blocks one after the other, each a sentence of about
/// 2.5 s with a gesture whose stroke lands on its fourth word (12 blocks:
/// about 30 s).
pub fn utterance(blocks: usize) -> String {
    let mut text = String::from("<bmls>\n");
    for i in 0..blocks {
        let lexeme = GESTURES[i % GESTURES.len()];
        let target = if lexeme == "point_at" {
            r#" target="picture""#
        } else {
            ""
        };
        text.push_str(&format!(
            r#"  <bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" id="b{i}" composition="APPEND">
    <speech id="s"><text>Then we went over to <sync id="tm"/>the far side of the market.</text></speech>
    <gesture id="g" lexeme="{lexeme}"{target} stroke="s:tm"/>
  </bml>
"#
        ));
    }
    text.push_str("</bmls>\n");
    text.replace(
        r#"<gesture id="g" lexeme="point_at" target="picture""#,
        r#"<pointing id="g" target="picture""#,
    )
}

/// A nameless file in `dir` for the parts written out of order.
fn scratch(dir: &Path, name: &str) -> File {
    let path = dir.join(format!(".{name}.scratch"));
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(true)
        .open(&path)
        .expect("scratch file");
    std::fs::remove_file(&path).expect("unlink");
    file
}

enum Encoder {
    Bvh(bvh::FrameWriter<File>),
    Json(json::FrameWriter<File, File>),
    Glb(glb::FrameWriter<File>),
}

/// Writes the frames as they come to `path`'s temporary file, renamed into
/// place by [`FileSink::finish`] (as `gestus realize -o` does).
pub struct FileSink {
    path: PathBuf,
    partial: PathBuf,
    format: Format,
    file: Option<File>,
    encoder: Option<Encoder>,
}

impl FileSink {
    pub fn new(path: &Path) -> FileSink {
        let name = path.file_name().expect("a file name").to_string_lossy();
        FileSink {
            path: path.to_path_buf(),
            partial: path.with_file_name(format!(".{name}.partial")),
            format: Format::from_path(path).expect("bvh, glb or json"),
            file: None,
            encoder: None,
        }
    }

    pub fn finish(self) {
        match self.encoder.expect("begun") {
            Encoder::Bvh(w) => drop(w.finish().expect("bvh")),
            Encoder::Json(w) => drop(w.finish().expect("json")),
            Encoder::Glb(w) => w.finish(None, &mut self.file.expect("file")).expect("glb"),
        }
        std::fs::rename(&self.partial, &self.path).expect("rename");
    }
}

impl FrameSink for FileSink {
    fn begin(&mut self, head: &ClipHead<'_>) -> Result<(), String> {
        let file = File::create(&self.partial).map_err(|e| e.to_string())?;
        let dir = self.path.parent().expect("a directory");
        let handle = file.try_clone().map_err(|e| e.to_string())?;
        let e = |e: gestus_export::ExportError| e.to_string();
        self.encoder = Some(match self.format {
            Format::Bvh => Encoder::Bvh(bvh::FrameWriter::new(head, handle).map_err(e)?),
            Format::Json => Encoder::Json(
                json::FrameWriter::new(head, handle, scratch(dir, "world")).map_err(e)?,
            ),
            _ => Encoder::Glb(glb::FrameWriter::new(head, scratch(dir, "channels")).map_err(e)?),
        });
        self.file = Some(file);
        Ok(())
    }

    fn frame(&mut self, pose: &Pose) -> Result<(), String> {
        let r = match self.encoder.as_mut().ok_or("not begun")? {
            Encoder::Bvh(w) => w.frame(pose),
            Encoder::Json(w) => w.frame(pose),
            Encoder::Glb(w) => w.frame(pose),
        };
        r.map_err(|e| e.to_string())
    }
}

/// Takes the frames and keeps none: realizing alone.
pub struct NoSink;

impl FrameSink for NoSink {
    fn begin(&mut self, _: &ClipHead<'_>) -> Result<(), String> {
        Ok(())
    }
    fn frame(&mut self, pose: &Pose) -> Result<(), String> {
        std::hint::black_box(pose);
        Ok(())
    }
}

/// Several file sinks fed the same frames.
pub struct Fan(pub Vec<FileSink>);

impl Fan {
    pub fn finish(self) {
        for sink in self.0 {
            sink.finish();
        }
    }
}

impl FrameSink for Fan {
    fn begin(&mut self, head: &ClipHead<'_>) -> Result<(), String> {
        self.0.iter_mut().try_for_each(|s| s.begin(head))
    }
    fn frame(&mut self, pose: &Pose) -> Result<(), String> {
        self.0.iter_mut().try_for_each(|s| s.frame(pose))
    }
}
