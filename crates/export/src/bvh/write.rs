//! The BVH writer.

use std::fmt::Write as _;
use std::io::Write;

use gestus_body::{Body, JointId, Pose};
use gestus_clip::{Clip, ClipHead};

use super::{layout, Layout};
use crate::error::ExportError;
use crate::number::push_fixed;
use crate::rotation::to_euler;
use crate::stream::Stream;

/// `v` with eight decimals, trailing zeros dropped, never `-0`.
fn push_number(out: &mut String, v: f64) {
    let mut bytes = Vec::with_capacity(24);
    push_fixed(&mut bytes, v);
    out.push_str(std::str::from_utf8(&bytes).unwrap_or("0"));
}

fn push_vec3(out: &mut String, v: &nalgebra::Vector3<f64>) {
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        push_number(out, *x);
    }
}

/// Writes the clip as BVH text into memory (see the module docs).
pub fn encode(clip: &Clip) -> Result<Vec<u8>, ExportError> {
    let mut bytes = Vec::new();
    write(clip, &mut bytes)?;
    Ok(bytes)
}

/// Streams the clip as BVH text to `out`, frame by frame through one
/// reused line buffer (see the module docs for the conventions). The clip
/// is checked before the first byte is written, so an encoding error
/// leaves `out` untouched; an I/O error may leave it partly written.
pub fn write(clip: &Clip, out: impl Write) -> Result<(), ExportError> {
    check(clip)?;
    let mut writer = FrameWriter::new(&ClipHead::of(clip), out)?;
    for pose in &clip.frames {
        writer.frame(pose)?;
    }
    writer.finish().map(|_| ())
}

/// A BVH file written as its frames come: the hierarchy and the frame
/// count first ([`FrameWriter::new`]), then one line per
/// [`frame`](FrameWriter::frame), formatted into one reused buffer that
/// goes out in large chunks. The bytes are those [`write`] makes of the
/// same frames.
pub struct FrameWriter<W: Write> {
    body: Body,
    layouts: Vec<Layout>,
    order: Vec<JointId>,
    /// Previous frame's Euler angles of joints written as Euler angles.
    previous: Vec<Option<[f64; 3]>>,
    expected: usize,
    written: usize,
    stream: Stream<W>,
}

impl<W: Write> FrameWriter<W> {
    /// Writes the hierarchy and the motion header for `head.frames` frames.
    pub fn new(head: &ClipHead<'_>, out: W) -> Result<FrameWriter<W>, ExportError> {
        let body = head.body;
        check_head(body, head.fps)?;
        let layouts: Vec<Layout> = (0..body.joints.len()).map(|j| layout(body, j)).collect();
        let children: Vec<Vec<JointId>> = (0..body.joints.len())
            .map(|j| body.children(j).collect())
            .collect();

        let mut header = String::from("HIERARCHY\n");
        write_joint(&mut header, body, &layouts, &children, 0, 0);
        header.push_str("MOTION\n");
        let _ = writeln!(header, "Frames: {}", head.frames);
        // The shortest decimal that reads back to 1/fps exactly.
        let _ = writeln!(header, "Frame Time: {}", 1.0 / head.fps);
        let mut stream = Stream::new(out);
        stream.buf.extend_from_slice(header.as_bytes());
        stream.record_done()?;
        Ok(FrameWriter {
            body: body.clone(),
            order: depth_first(&children),
            previous: vec![None; body.joints.len()],
            layouts,
            expected: head.frames,
            written: 0,
            stream,
        })
    }

    /// Writes the next frame's line; a pose that does not fit the body (or
    /// is not finite), or one more than announced, is an error.
    pub fn frame(&mut self, pose: &Pose) -> Result<(), ExportError> {
        let i = self.written;
        check_pose(&self.body, i, pose)?;
        if i >= self.expected {
            return Err(refuse(format!(
                "frame {i} is one more than the {} announced",
                self.expected
            )));
        }
        let body = &self.body;
        let line = &mut self.stream.buf;
        for (i, x) in pose.root_position.iter().enumerate() {
            if i > 0 {
                line.push(b' ');
            }
            push_fixed(line, *x);
        }
        for &j in &self.order {
            let angles = match &self.layouts[j].direct {
                Some(map) => map.map(|slot| slot.map_or(0.0, |(d, sign)| sign * pose.q[d])),
                None => {
                    let r = body.local_rotation(j, &pose.q);
                    let a = to_euler(self.layouts[j].order, &r, self.previous[j]);
                    self.previous[j] = Some(a);
                    a
                }
            };
            for a in angles {
                line.push(b' ');
                push_fixed(line, a.to_degrees());
            }
        }
        line.push(b'\n');
        self.written += 1;
        self.stream.record_done()
    }

    /// Writes what is buffered and hands back the writer; fewer frames
    /// than announced is an error.
    pub fn finish(self) -> Result<W, ExportError> {
        if self.written != self.expected {
            return Err(refuse(format!(
                "{} frames were announced, {} written",
                self.expected, self.written
            )));
        }
        self.stream.into_inner()
    }
}

fn refuse(message: String) -> ExportError {
    ExportError::Encode {
        format: "BVH",
        message,
    }
}

/// What BVH cannot hold of a body and frame rate.
fn check_head(body: &Body, fps: f64) -> Result<(), ExportError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(refuse(format!(
            "the frame rate must be positive, found {fps}"
        )));
    }
    if body.joints.first().is_none_or(|j| j.parent.is_some()) {
        return Err(refuse("the body's first joint must be its root".into()));
    }
    Ok(())
}

/// What BVH cannot hold of frame `i`.
fn check_pose(body: &Body, i: usize, pose: &Pose) -> Result<(), ExportError> {
    if pose.q.len() != body.dofs.len() {
        return Err(refuse(format!(
            "frame {i} has {} DOF values, the body has {}",
            pose.q.len(),
            body.dofs.len()
        )));
    }
    if !pose
        .q
        .iter()
        .chain(pose.root_position.iter())
        .all(|v| v.is_finite())
    {
        return Err(refuse(format!(
            "frame {i} holds a value that is not a finite number"
        )));
    }
    Ok(())
}

/// What BVH cannot hold, found before anything is written.
fn check(clip: &Clip) -> Result<(), ExportError> {
    check_head(&clip.body, clip.fps)?;
    for (i, pose) in clip.frames.iter().enumerate() {
        check_pose(&clip.body, i, pose)?;
    }
    Ok(())
}

/// Joints in the order their channels appear: depth first from the root,
/// children in index order.
fn depth_first(children: &[Vec<JointId>]) -> Vec<JointId> {
    let mut order = Vec::with_capacity(children.len());
    let mut stack = vec![0];
    while let Some(j) = stack.pop() {
        order.push(j);
        stack.extend(children[j].iter().rev());
    }
    order
}

fn write_joint(
    out: &mut String,
    body: &Body,
    layouts: &[Layout],
    children: &[Vec<JointId>],
    joint: JointId,
    depth: usize,
) {
    let indent = "\t".repeat(depth);
    let j = &body.joints[joint];
    let keyword = if depth == 0 { "ROOT" } else { "JOINT" };
    let _ = writeln!(out, "{indent}{keyword} {}", j.name);
    let _ = writeln!(out, "{indent}{{");
    out.push_str(&indent);
    out.push_str("\tOFFSET ");
    if depth == 0 {
        // The root's position is all in its channels.
        out.push_str("0 0 0");
    } else {
        push_vec3(out, &j.offset);
    }
    out.push('\n');
    let rotations = layouts[joint]
        .order
        .map(|a| format!("{}rotation", a.letter()))
        .join(" ");
    if depth == 0 {
        let _ = writeln!(
            out,
            "{indent}\tCHANNELS 6 Xposition Yposition Zposition {rotations}"
        );
    } else {
        let _ = writeln!(out, "{indent}\tCHANNELS 3 {rotations}");
    }
    for &c in &children[joint] {
        write_joint(out, body, layouts, children, c, depth + 1);
    }
    if children[joint].is_empty() {
        let _ = writeln!(out, "{indent}\tEnd Site");
        let _ = writeln!(out, "{indent}\t{{");
        out.push_str(&indent);
        out.push_str("\t\tOFFSET ");
        push_vec3(out, &j.end_site.unwrap_or_else(nalgebra::Vector3::zeros));
        out.push('\n');
        let _ = writeln!(out, "{indent}\t}}");
    }
    let _ = writeln!(out, "{indent}}}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_numbers_are_short_and_exact_to_the_eighth_decimal() {
        let mut s = String::new();
        for v in [0.0, -0.0, 1.5, -2.0, 0.123456789, -1e-12, 12.000000004] {
            push_number(&mut s, v);
            s.push(' ');
        }
        assert_eq!(s, "0 0 1.5 -2 0.12345679 0 12 ");
    }
}
