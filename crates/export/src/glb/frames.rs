//! A `.glb` written as its frames come. glTF keeps each animation channel
//! contiguous (all key times, then all of the root's translations, then
//! each animated joint's rotations), while a renderer gives every channel
//! of one frame at a time, and the document (which names the warnings of
//! the whole render in its extras) precedes the binary chunk. So the keys
//! of a block of [`BLOCK`] frames are gathered per channel and written at
//! their channel's final offset in a [`ChannelStore`] (a temporary file, or
//! memory); [`FrameWriter::finish`] then writes the document, the mesh and
//! the stored channels in file order. Memory holds one block, whatever the
//! length of the clip.

use std::io::Write;

use gestus_body::{Body, JointId, Pose};
use gestus_clip::ClipHead;
use nalgebra::UnitQuaternion;

use super::{document, encode_error, quat32};
use crate::error::ExportError;
use crate::spill::ChannelStore;
use crate::stream::write_error;

/// Frames whose keys are gathered before they go to the store.
const BLOCK: usize = 256;

/// Key time of frame `i` in single precision, as glTF stores it.
pub(super) fn key_time(i: usize, fps: f64) -> f32 {
    (i as f64 / fps) as f32
}

/// Bytes per key of each channel: times, the root's translation, then one
/// rotation per animated joint.
fn channel_widths(animated: usize) -> Vec<usize> {
    let mut widths = vec![4, 12];
    widths.extend(std::iter::repeat_n(16, animated));
    widths
}

/// Where each channel starts in the reserved part of the chunk, for
/// `frames` keys per channel (no padding: every width is a multiple of 4).
pub(super) fn channel_offsets(animated: usize, frames: usize) -> Vec<u64> {
    let mut at = 0u64;
    channel_widths(animated)
        .into_iter()
        .map(|w| {
            let start = at;
            at += (w * frames) as u64;
            start
        })
        .collect()
}

/// A `.glb` of the skinned gestus figure, fed frame by frame (see the
/// module docs). The bytes are those [`super::encode_with_extras`] makes
/// of the same frames.
pub struct FrameWriter<S: ChannelStore> {
    body: Body,
    fps: f64,
    expected: usize,
    written: usize,
    first: Option<Pose>,
    /// Joints with DOFs, in joint order: one rotation channel each.
    animated: Vec<JointId>,
    previous: Vec<Option<UnitQuaternion<f64>>>,
    widths: Vec<usize>,
    offsets: Vec<u64>,
    /// The keys of the frames since `block_start`, per channel.
    block: Vec<Vec<u8>>,
    block_start: usize,
    store: S,
}

impl<S: ChannelStore> FrameWriter<S> {
    /// A writer for `head.frames` frames whose channels go to `store`.
    pub fn new(head: &ClipHead<'_>, store: S) -> Result<FrameWriter<S>, ExportError> {
        let body = head.body;
        if body.joints.first().is_none_or(|j| j.parent.is_some()) {
            return Err(encode_error("the body's first joint must be its root"));
        }
        if (1..head.frames).any(|i| key_time(i, head.fps) <= key_time(i - 1, head.fps)) {
            return Err(encode_error(
                "key times are not strictly increasing in single precision (clip too long for its frame rate)",
            ));
        }
        let animated: Vec<JointId> = (0..body.joints.len())
            .filter(|&j| !body.joints[j].dofs.is_empty())
            .collect();
        let widths = channel_widths(animated.len());
        let keys = BLOCK.min(head.frames.max(1));
        Ok(FrameWriter {
            body: body.clone(),
            fps: head.fps,
            expected: head.frames,
            written: 0,
            first: None,
            previous: vec![None; animated.len()],
            offsets: channel_offsets(animated.len(), head.frames),
            block: widths
                .iter()
                .map(|w| Vec::with_capacity(w * keys))
                .collect(),
            widths,
            animated,
            block_start: 0,
            store,
        })
    }

    /// Adds the next frame's keys; a pose that does not fit the body, or
    /// one more than announced, is an error.
    pub fn frame(&mut self, f: &Pose) -> Result<(), ExportError> {
        let i = self.written;
        if f.q.len() != self.body.dofs.len() {
            return Err(encode_error(format!(
                "frame {i} has {} DOF values, the body has {}",
                f.q.len(),
                self.body.dofs.len()
            )));
        }
        if i >= self.expected {
            return Err(encode_error(format!(
                "frame {i} is one more than the {} announced",
                self.expected
            )));
        }
        if self.first.is_none() {
            self.first = Some(f.clone());
        }
        self.block[0].extend_from_slice(&key_time(i, self.fps).to_le_bytes());
        for x in f.root_position.iter() {
            self.block[1].extend_from_slice(&(*x as f32).to_le_bytes());
        }
        for (k, &j) in self.animated.iter().enumerate() {
            let mut q = self.body.local_rotation(j, &f.q);
            // Keep neighbouring keys in one hemisphere, so interpolation
            // takes the short way.
            if let Some(p) = self.previous[k] {
                if p.coords.dot(&q.coords) < 0.0 {
                    q = UnitQuaternion::new_unchecked(-q.into_inner());
                }
            }
            self.previous[k] = Some(q);
            for c in quat32(&q) {
                self.block[2 + k].extend_from_slice(&c.to_le_bytes());
            }
        }
        self.written += 1;
        if self.written - self.block_start == BLOCK {
            self.flush_block()?;
        }
        Ok(())
    }

    /// Writes the gathered keys at their channels' offsets.
    fn flush_block(&mut self) -> Result<(), ExportError> {
        for (c, keys) in self.block.iter_mut().enumerate() {
            let at = self.offsets[c] + (self.widths[c] * self.block_start) as u64;
            self.store.write_at(at, keys).map_err(write_error)?;
            keys.clear();
        }
        self.block_start = self.written;
        Ok(())
    }

    /// Writes the whole file to `out`, its document's `extras` being
    /// `extras` when given; fewer frames than announced is an error.
    pub fn finish(
        mut self,
        extras: Option<serde_json::Value>,
        out: &mut impl Write,
    ) -> Result<(), ExportError> {
        if self.written != self.expected {
            return Err(encode_error(format!(
                "{} frames were announced, {} written",
                self.expected, self.written
            )));
        }
        self.flush_block()?;
        let builder = document(&self.body, self.first.as_ref(), self.fps, self.expected)?;
        builder
            .finish_into(extras, &mut self.store, out)
            .map_err(write_error)
    }
}
