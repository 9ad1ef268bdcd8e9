//! Animation outputs written as the frames are rendered: each file's
//! encoder is fed every frame as it comes ([`gestus_pipeline::FrameSink`]),
//! into the output's staging file, so memory does not grow with the clip.
//! BVH and JSON are written frame by frame (JSON's world positions, which
//! follow all frames in the file, through a nameless temporary file beside
//! it); a `.glb` of the gestus figure gathers its channels in a nameless
//! temporary file at their final offsets and is assembled when the last
//! frame is in (its document, which lists the render's warnings, comes
//! first in the file). A `.glb` of an avatar and a `.vrma` are made from
//! the whole clip (their document is the model's), so with one of them the
//! clip is kept in memory. Nothing is put in place before [`commit`].

use std::fs::File;
use std::path::{Path, PathBuf};

use gestus_avatar::Avatar;
use gestus_body::Pose;
use gestus_clip::{ClipHead, SpeechTrack};
use gestus_export::glb::notes::ViewerNotes;
use gestus_export::{bvh, glb, json, ExportError, Format};
use gestus_pipeline::{ClipCollector, FrameSink};

use crate::failure::Failure;
use crate::output::Staged;

/// Every animation output of one realization.
pub struct ClipOutputs<'a> {
    outputs: Vec<Output>,
    avatar: Option<&'a Avatar>,
    /// The clip, for outputs made from the whole of it.
    whole: Option<ClipCollector>,
    speech: Option<SpeechTrack>,
}

struct Output {
    staged: Staged,
    format: Format,
    encoder: Encoder,
}

/// How one output takes its frames.
enum Encoder {
    /// Not begun yet.
    Waiting,
    Bvh(bvh::FrameWriter<File>),
    Json(json::FrameWriter<File, File>),
    Glb(glb::FrameWriter<File>),
    /// From the whole clip, at the end.
    Whole,
}

fn failed(path: &Path, e: impl std::fmt::Display) -> String {
    format!("{}: {e}", path.display())
}

impl<'a> ClipOutputs<'a> {
    /// Opens the staging file of every path (format from the extension,
    /// already checked); `.glb` outputs are `avatar` with the animation
    /// when there is one.
    pub fn open(paths: &[PathBuf], avatar: Option<&'a Avatar>) -> Result<ClipOutputs<'a>, Failure> {
        let mut outputs = Vec::with_capacity(paths.len());
        let mut whole = false;
        for path in paths {
            let format = Format::from_path(path).ok_or_else(|| {
                Failure::BadInput(format!(
                    "{}: unknown output format; expected a file name ending in .bvh, .glb, .vrma or .json",
                    path.display()
                ))
            })?;
            whole |= format == Format::Vrma || (format == Format::Glb && avatar.is_some());
            outputs.push(Output {
                staged: Staged::open(path)?,
                format,
                encoder: Encoder::Waiting,
            });
        }
        Ok(ClipOutputs {
            outputs,
            avatar,
            whole: whole.then(ClipCollector::default),
            speech: None,
        })
    }

    /// Completes every file; a `.glb` carries `notes` in its extras
    /// (`{"gestus": …}`) when given. The files are still staged: hand them
    /// to [`crate::output::commit`].
    pub fn finish(self, notes: Option<&ViewerNotes>) -> Result<Vec<Staged>, Failure> {
        let speech = self.speech.as_ref();
        let extras = notes.map(|n| serde_json::json!({ "gestus": n.to_json_with(speech) }));
        let clip = self.whole.and_then(ClipCollector::into_clip);
        let mut staged = Vec::with_capacity(self.outputs.len());
        for mut output in self.outputs {
            let path = output.staged.path.clone();
            let environment = |e: ExportError| Failure::Environment(failed(&path, e));
            match output.encoder {
                Encoder::Waiting => {
                    return Err(Failure::Environment(failed(&path, "no animation was made")))
                }
                Encoder::Bvh(w) => drop(w.finish().map_err(environment)?),
                Encoder::Json(w) => drop(w.finish().map_err(environment)?),
                Encoder::Glb(w) => w
                    .finish(extras.clone(), output.staged.file())
                    .map_err(environment)?,
                Encoder::Whole => {
                    let Some(clip) = &clip else {
                        return Err(Failure::Environment(failed(&path, "no animation was made")));
                    };
                    let bytes = match (output.format, self.avatar) {
                        (Format::Glb, Some(a)) => a
                            .animate(clip, extras.clone())
                            .map_err(|e| Failure::BadInput(e.to_string()))?,
                        (format, _) => gestus_export::encode(clip, format).map_err(environment)?,
                    };
                    use std::io::Write;
                    output
                        .staged
                        .file()
                        .write_all(&bytes)
                        .and_then(|()| output.staged.file().flush())
                        .map_err(|e| {
                            Failure::Environment(failed(&path, format!("cannot write: {e}")))
                        })?;
                }
            }
            staged.push(output.staged);
        }
        Ok(staged)
    }
}

impl FrameSink for ClipOutputs<'_> {
    fn begin(&mut self, head: &ClipHead<'_>) -> Result<(), String> {
        self.speech = head.speech.cloned();
        if let Some(whole) = &mut self.whole {
            whole.begin(head)?;
        }
        for output in &mut self.outputs {
            let file = output.staged.handle()?;
            let path = &output.staged.path;
            output.encoder = match output.format {
                Format::Bvh => {
                    Encoder::Bvh(bvh::FrameWriter::new(head, file).map_err(|e| failed(path, e))?)
                }
                Format::Json => {
                    let world = output.staged.scratch().map_err(|e| e.to_string())?;
                    Encoder::Json(
                        json::FrameWriter::new(head, file, world).map_err(|e| failed(path, e))?,
                    )
                }
                Format::Glb if self.avatar.is_none() => {
                    let channels = output.staged.scratch().map_err(|e| e.to_string())?;
                    Encoder::Glb(
                        glb::FrameWriter::new(head, channels).map_err(|e| failed(path, e))?,
                    )
                }
                Format::Glb | Format::Vrma => Encoder::Whole,
            };
        }
        Ok(())
    }

    fn frame(&mut self, pose: &Pose) -> Result<(), String> {
        if let Some(whole) = &mut self.whole {
            whole.frame(pose)?;
        }
        for output in &mut self.outputs {
            let path = &output.staged.path;
            match &mut output.encoder {
                Encoder::Bvh(w) => w.frame(pose).map_err(|e| failed(path, e))?,
                Encoder::Json(w) => w.frame(pose).map_err(|e| failed(path, e))?,
                Encoder::Glb(w) => w.frame(pose).map_err(|e| failed(path, e))?,
                Encoder::Waiting | Encoder::Whole => {}
            }
        }
        Ok(())
    }
}
