//! gestus-export: a [`Clip`] to BVH, glTF 2.0 binary (`.glb`), VRM
//! Animation (`.vrma`, written by gestus-avatar) and JSON, and
//! BVH / JSON back to a clip.
//!
//! Units are metres, seconds and radians (BVH angles in degrees, as the
//! format requires); the frame is +Y up with the agent facing +Z and its left
//! on +X. The formats are specified in docs/formats.md.
//!
//! ```no_run
//! use gestus_export::{encode, read_clip, Format};
//! # fn demo(clip: &gestus_clip::Clip) -> Result<(), gestus_export::ExportError> {
//! let bytes = encode(clip, Format::Bvh)?;
//! std::fs::write("wave.bvh", &bytes).expect("write");
//! let back = read_clip(std::path::Path::new("wave.bvh"))?;
//! assert_eq!(back.frames.len(), clip.frames.len());
//! # Ok(()) }
//! ```

pub mod bvh;
pub mod error;
pub mod glb;
pub mod json;
mod number;
pub mod rotation;
pub mod spill;
mod stream;

use std::path::Path;

use gestus_clip::Clip;

pub use error::ExportError;

/// An output format, chosen by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// Biovision hierarchy (`.bvh`): skeleton and per-frame channels.
    Bvh,
    /// glTF 2.0 binary (`.glb`): skeleton nodes, a mannequin, one animation.
    Glb,
    /// The gestus JSON clip (`.json`).
    Json,
    /// VRM Animation (`.vrma`): the motion on VRM humanoid bones, for any
    /// VRM 1.0 model.
    Vrma,
}

impl Format {
    /// The format named by the file's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "bvh" => Some(Format::Bvh),
            "glb" => Some(Format::Glb),
            "json" => Some(Format::Json),
            "vrma" => Some(Format::Vrma),
            _ => None,
        }
    }

    /// The usual file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Bvh => "bvh",
            Format::Glb => "glb",
            Format::Json => "json",
            Format::Vrma => "vrma",
        }
    }
}

/// The whole file for `clip` in `format`, in memory.
pub fn encode(clip: &Clip, format: Format) -> Result<Vec<u8>, ExportError> {
    match format {
        Format::Json => json::encode(clip),
        Format::Bvh => bvh::encode(clip),
        Format::Glb => glb::encode(clip),
        Format::Vrma => gestus_avatar::vrma::encode(clip).map_err(|message| ExportError::Encode {
            format: "VRM Animation",
            message,
        }),
    }
}

/// Streams the file for `clip` in `format` to `out`, frame by frame: the
/// file is never held in memory whole (glTF and VRM Animation, whose
/// binary chunk follows its JSON index, are built in memory first). Nothing is written when the clip
/// cannot be encoded; an I/O error may leave `out` partly written, so
/// write to a temporary file and rename it into place.
pub fn write(clip: &Clip, format: Format, out: impl std::io::Write) -> Result<(), ExportError> {
    match format {
        Format::Json => json::write(clip, out),
        Format::Bvh => bvh::write(clip, out),
        Format::Glb | Format::Vrma => {
            let bytes = encode(clip, format)?;
            let mut out = out;
            out.write_all(&bytes)
                .and_then(|()| out.flush())
                .map_err(|e| ExportError::Write {
                    message: e.to_string(),
                })
        }
    }
}

/// Reads a clip from a gestus JSON or a BVH file (by extension).
pub fn read_clip(path: &Path) -> Result<Clip, ExportError> {
    let format = Format::from_path(path).filter(|f| matches!(f, Format::Bvh | Format::Json));
    let Some(format) = format else {
        return Err(ExportError::UnknownFormat {
            path: path.to_path_buf(),
        });
    };
    let text = std::fs::read_to_string(path).map_err(|e| ExportError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    match format {
        Format::Json => json::decode(&text, path),
        Format::Bvh => bvh::decode(&text, path),
        Format::Glb | Format::Vrma => Err(ExportError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}
