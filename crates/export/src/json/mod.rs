//! The gestus JSON clip format (schema in docs/formats.md).
//!
//! One document holds the skeleton (joint names, parents, offsets, end
//! sites), the DOFs (names, axes, limits), the frame rate and every frame's
//! root position and DOF values, plus the world position of every joint at
//! every frame (derived data for plotting and checking; ignored on reading),
//! and, optionally, the words and sync points spoken along the clip.
//! Numbers are written in the shortest form that reads back to the same
//! `f64`, so a write → read round trip is exact (the derived world
//! positions to 10⁻⁸ m). The writer streams: one line per frame.

mod parse;
mod speech;

use std::fmt::Write as _;
use std::path::Path;

use gestus_body::{Body, JointFrames, Pose, Proportions};
use gestus_clip::{Clip, ClipHead};
use nalgebra::Vector3;

use crate::error::{ExportError, Source};
use crate::number::{push_fixed, push_shortest};
use crate::spill::Spill;
use crate::stream::{write_error, Stream};
use parse::{Kind, Value};

/// The value of the document's `format` member.
pub const FORMAT_NAME: &str = "gestus-clip";
/// The schema version this crate writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// Shortest decimal that reads back to the same `f64` (non-finite values
/// never reach here: clips and bodies are checked to be finite).
fn num(out: &mut String, v: f64) {
    let mut buffer = ryu::Buffer::new();
    out.push_str(buffer.format_finite(v));
}

fn vec3(out: &mut String, v: &Vector3<f64>) {
    out.push('[');
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        num(out, *x);
    }
    out.push(']');
}

/// [`vec3`] into a byte line, each number by `number`.
fn vec3_bytes(out: &mut Vec<u8>, v: &Vector3<f64>, number: fn(&mut Vec<u8>, f64)) {
    out.push(b'[');
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            out.extend_from_slice(b", ");
        }
        number(out, *x);
    }
    out.push(b']');
}

fn string(out: &mut String, s: &str) {
    let text = serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into());
    out.push_str(&text);
}

fn not_finite(what: String) -> ExportError {
    ExportError::Encode {
        format: "JSON",
        message: format!("{what} is not a finite number"),
    }
}

/// The frame rate, the body's numbers and the speech track can be written.
fn check_head(head: &ClipHead<'_>) -> Result<(), ExportError> {
    if !(head.fps.is_finite() && head.fps > 0.0) {
        return Err(not_finite(format!("the frame rate {}", head.fps)));
    }
    for j in &head.body.joints {
        if !j
            .offset
            .iter()
            .chain(j.end_site.iter().flatten())
            .all(|v| v.is_finite())
        {
            return Err(not_finite(format!("the offset of joint `{}`", j.name)));
        }
    }
    for d in &head.body.dofs {
        if ![d.min, d.max, d.rest].iter().all(|v| v.is_finite()) {
            return Err(not_finite(format!("a limit of DOF `{}`", d.name)));
        }
    }
    if let Some(track) = head.speech {
        track.check().map_err(|message| ExportError::Encode {
            format: "JSON",
            message,
        })?;
    }
    Ok(())
}

/// Frame `i` fits the body and is finite.
fn check_frame(body: &Body, i: usize, f: &Pose) -> Result<(), ExportError> {
    if f.q.len() != body.dofs.len() {
        return Err(ExportError::Encode {
            format: "JSON",
            message: format!(
                "frame {i} has {} DOF values, the body has {}",
                f.q.len(),
                body.dofs.len()
            ),
        });
    }
    if !f
        .q
        .iter()
        .chain(f.root_position.iter())
        .all(|v| v.is_finite())
    {
        return Err(not_finite(format!("a value of frame {i}")));
    }
    Ok(())
}

/// Writes the clip as a gestus JSON document (with world positions) into
/// memory.
pub fn encode(clip: &Clip) -> Result<Vec<u8>, ExportError> {
    let mut bytes = Vec::new();
    write(clip, &mut bytes)?;
    Ok(bytes)
}

/// Streams the clip as a gestus JSON document (with world positions) to
/// `out`: the skeleton first, then one line per frame formatted into one
/// reused buffer. The clip is checked before the first byte is written.
pub fn write(clip: &Clip, out: impl std::io::Write) -> Result<(), ExportError> {
    let head = ClipHead::of(clip);
    check_head(&head)?;
    for (i, f) in clip.frames.iter().enumerate() {
        check_frame(&clip.body, i, f)?;
    }
    let mut writer = FrameWriter::new(&head, out, Vec::new())?;
    for f in &clip.frames {
        writer.frame(f)?;
    }
    writer.finish().map(|_| ())
}

/// A gestus JSON document written as its frames come: the skeleton first
/// ([`FrameWriter::new`]), then each [`frame`](FrameWriter::frame)'s line;
/// the frame's world positions, which the document lists after all frames,
/// go to `world` (a [`Spill`]: a temporary file, or memory) and are
/// appended by [`finish`](FrameWriter::finish). The bytes are those
/// [`write`] makes of the same frames.
pub struct FrameWriter<W: std::io::Write, S: Spill> {
    body: Body,
    expected: usize,
    written: usize,
    stream: Stream<W>,
    world: Stream<S>,
    joints: JointFrames,
}

impl<W: std::io::Write, S: Spill> FrameWriter<W, S> {
    /// Writes everything before the first frame: format, frame rate and
    /// count, proportions, speech, joints and DOFs.
    pub fn new(head: &ClipHead<'_>, out: W, world: S) -> Result<FrameWriter<W, S>, ExportError> {
        check_head(head)?;
        let body = head.body;
        let mut o = String::new();
        o.push_str("{\n");
        let _ = writeln!(o, "  \"format\": \"{FORMAT_NAME}\",");
        let _ = writeln!(o, "  \"version\": {FORMAT_VERSION},");
        o.push_str("  \"units\": {\"length\": \"m\", \"angle\": \"rad\", \"time\": \"s\"},\n");
        o.push_str("  \"fps\": ");
        num(&mut o, head.fps);
        o.push_str(",\n");
        let _ = writeln!(o, "  \"frame_count\": {},", head.frames);
        let proportions =
            serde_json::to_string(&body.proportions).map_err(|e| ExportError::Encode {
                format: "JSON",
                message: e.to_string(),
            })?;
        let _ = writeln!(o, "  \"proportions\": {proportions},");
        if let Some(track) = head.speech {
            speech::write(&mut o, track);
        }
        write_skeleton(&mut o, body);
        o.push_str("  \"frames\": [\n");
        let mut stream = Stream::new(out);
        stream.buf.extend_from_slice(o.as_bytes());
        stream.record_done()?;
        Ok(FrameWriter {
            body: body.clone(),
            expected: head.frames,
            written: 0,
            stream,
            world: Stream::new(world),
            joints: body.forward(&body.zero_pose()),
        })
    }

    /// Writes the next frame (its world positions to the spill); a pose
    /// that does not fit the body, or one more than announced, is an error.
    pub fn frame(&mut self, f: &Pose) -> Result<(), ExportError> {
        let i = self.written;
        check_frame(&self.body, i, f)?;
        if i >= self.expected {
            return Err(ExportError::Encode {
                format: "JSON",
                message: format!("frame {i} is one more than the {} announced", self.expected),
            });
        }
        let last = i + 1 == self.expected;
        let line = &mut self.stream.buf;
        line.extend_from_slice(b"    {\"root_position\": ");
        vec3_bytes(line, &f.root_position, push_shortest);
        line.extend_from_slice(b", \"q\": [");
        for (k, v) in f.q.iter().enumerate() {
            if k > 0 {
                line.extend_from_slice(b", ");
            }
            push_shortest(line, *v);
        }
        line.extend_from_slice(if last { b"]}\n" } else { b"]},\n" });
        self.stream.record_done()?;

        self.body.forward_into(f, &mut self.joints);
        let line = &mut self.world.buf;
        line.extend_from_slice(b"    [");
        for (k, p) in self.joints.position.iter().enumerate() {
            if k > 0 {
                line.extend_from_slice(b", ");
            }
            // Derived data, to 10⁻⁸ m: the short fixed form (the frames
            // above carry the exact values).
            vec3_bytes(line, p, push_fixed);
        }
        line.extend_from_slice(if last { b"]\n" } else { b"],\n" });
        self.world.record_done()?;
        self.written += 1;
        Ok(())
    }

    /// Appends the world positions, closes the document and hands back the
    /// writer; fewer frames than announced is an error.
    pub fn finish(mut self) -> Result<W, ExportError> {
        if self.written != self.expected {
            return Err(ExportError::Encode {
                format: "JSON",
                message: format!(
                    "{} frames were announced, {} written",
                    self.expected, self.written
                ),
            });
        }
        let mut world = self.world.into_inner()?;
        self.stream
            .buf
            .extend_from_slice(b"  ],\n  \"world_positions\": [\n");
        let mut out = self.stream.into_inner()?;
        world.append_to(&mut out).map_err(write_error)?;
        let mut tail = Stream::new(out);
        tail.buf.extend_from_slice(b"  ]\n}\n");
        tail.into_inner()
    }
}

/// The `joints` and `dofs` members.
fn write_skeleton(o: &mut String, body: &Body) {
    o.push_str("  \"joints\": [\n");
    for (i, j) in body.joints.iter().enumerate() {
        o.push_str("    {\"name\": ");
        string(o, &j.name);
        o.push_str(", \"parent\": ");
        match j.parent {
            Some(p) => string(o, &body.joints[p].name),
            None => o.push_str("null"),
        }
        o.push_str(", \"offset\": ");
        vec3(o, &j.offset);
        o.push_str(", \"end_site\": ");
        match &j.end_site {
            Some(e) => vec3(o, e),
            None => o.push_str("null"),
        }
        o.push_str(", \"dofs\": [");
        for (k, d) in j.dofs.clone().enumerate() {
            if k > 0 {
                o.push_str(", ");
            }
            string(o, &body.dofs[d].name);
        }
        o.push_str("]}");
        o.push_str(if i + 1 < body.joints.len() {
            ",\n"
        } else {
            "\n"
        });
    }
    o.push_str("  ],\n");

    o.push_str("  \"dofs\": [\n");
    for (i, d) in body.dofs.iter().enumerate() {
        o.push_str("    {\"name\": ");
        string(o, &d.name);
        o.push_str(", \"joint\": ");
        string(o, &body.joints[d.joint].name);
        o.push_str(", \"axis\": ");
        vec3(o, &d.axis);
        for (key, v) in [("min", d.min), ("max", d.max), ("rest", d.rest)] {
            let _ = write!(o, ", \"{key}\": ");
            num(o, v);
        }
        o.push_str(", \"anatomical\": ");
        string(o, &d.anatomical);
        o.push('}');
        o.push_str(if i + 1 < body.dofs.len() { ",\n" } else { "\n" });
    }
    o.push_str("  ],\n");
}

/// Reads a gestus JSON document; `path` names the file in errors.
pub fn decode(text: &str, path: &Path) -> Result<Clip, ExportError> {
    let src = Source { path, text };
    let root = parse::parse(text).map_err(|e| src.error_at(e.offset, e.message))?;
    let doc = Obj::new(&src, &root, "the document")?;
    doc.only(&[
        "format",
        "version",
        "units",
        "fps",
        "frame_count",
        "proportions",
        "speech",
        "joints",
        "dofs",
        "frames",
        "world_positions",
    ])?;

    let format = doc.get("format")?;
    if src.string(format)? != FORMAT_NAME {
        return Err(src.error_at(format.offset, format!("expected \"{FORMAT_NAME}\"")));
    }
    let version = doc.get("version")?;
    if src.number(version)? != FORMAT_VERSION as f64 {
        return Err(src.error_at(
            version.offset,
            format!("unsupported version (this reader knows version {FORMAT_VERSION})"),
        ));
    }
    if let Some(units) = doc.opt("units") {
        let u = Obj::new(&src, units, "`units`")?;
        u.only(&["length", "angle", "time"])?;
        for (key, want) in [("length", "m"), ("angle", "rad"), ("time", "s")] {
            if let Some(v) = u.opt(key) {
                if src.string(v)? != want {
                    return Err(src.error_at(v.offset, format!("expected \"{want}\"")));
                }
            }
        }
    }
    let fps_value = doc.get("fps")?;
    let fps = src.number(fps_value)?;

    let prop_value = doc.get("proportions")?;
    let proportions: Proportions = serde_json::from_value(to_serde(prop_value))
        .map_err(|e| src.error_at(prop_value.offset, format!("bad proportions: {e}")))?;
    let mut body = Body::from_proportions(&proportions);
    read_joints(&src, doc.get("joints")?, &mut body)?;
    read_dofs(&src, doc.get("dofs")?, &mut body)?;

    let mut clip =
        Clip::new(body, fps).map_err(|e| src.error_at(fps_value.offset, e.to_string()))?;
    let frames = src.array(doc.get("frames")?)?;
    if let Some(count) = doc.opt("frame_count") {
        if src.number(count)? != frames.len() as f64 {
            return Err(src.error_at(
                count.offset,
                format!(
                    "`frame_count` says {} but `frames` has {} entries",
                    src.number(count)?,
                    frames.len()
                ),
            ));
        }
    }
    let n_dofs = clip.body.dofs.len();
    for f in frames {
        let obj = Obj::new(&src, f, "a frame")?;
        obj.only(&["root_position", "q"])?;
        let root_position = src.vec3(obj.get("root_position")?)?;
        let q_value = obj.get("q")?;
        let items = src.array(q_value)?;
        if items.len() != n_dofs {
            return Err(src.error_at(
                q_value.offset,
                format!("expected {n_dofs} DOF values, found {}", items.len()),
            ));
        }
        let q = items
            .iter()
            .map(|v| src.number(v))
            .collect::<Result<Vec<_>, _>>()?;
        clip.push(gestus_body::Pose { root_position, q })
            .map_err(|e| src.error_at(f.offset, e.to_string()))?;
    }
    if let Some(w) = doc.opt("world_positions") {
        src.array(w)?;
    }
    if let Some(track) = doc.opt("speech") {
        clip.speech = Some(speech::read(&src, track)?);
    }
    Ok(clip)
}

fn read_joints(src: &Source, value: &Value, body: &mut Body) -> Result<(), ExportError> {
    let items = src.array(value)?;
    if items.len() != body.joints.len() {
        return Err(src.error_at(
            value.offset,
            format!(
                "expected the {} joints of the gestus body, found {}",
                body.joints.len(),
                items.len()
            ),
        ));
    }
    for (i, item) in items.iter().enumerate() {
        let obj = Obj::new(src, item, "a joint")?;
        obj.only(&["name", "parent", "offset", "end_site", "dofs"])?;
        let name_value = obj.get("name")?;
        let name = src.string(name_value)?;
        let want = body.joints[i].name.clone();
        if name != want {
            return Err(src.error_at(
                name_value.offset,
                format!("expected joint `{want}` at position {i}, found `{name}`"),
            ));
        }
        let parent_value = obj.get("parent")?;
        let parent = match &parent_value.kind {
            Kind::Null => None,
            _ => Some(src.string(parent_value)?),
        };
        let want_parent = body.joints[i].parent.map(|p| body.joints[p].name.clone());
        if parent != want_parent.as_deref() {
            return Err(src.error_at(
                parent_value.offset,
                format!(
                    "the parent of `{want}` is {}",
                    want_parent.map_or("null".to_string(), |p| format!("`{p}`"))
                ),
            ));
        }
        body.joints[i].offset = src.vec3(obj.get("offset")?)?;
        let end_value = obj.get("end_site")?;
        body.joints[i].end_site = match end_value.kind {
            Kind::Null => None,
            _ => Some(src.vec3(end_value)?),
        };
        let dofs_value = obj.get("dofs")?;
        let names = src.array(dofs_value)?;
        let want: Vec<&str> = body.joints[i]
            .dofs
            .clone()
            .map(|d| body.dofs[d].name.as_str())
            .collect();
        let found = names
            .iter()
            .map(|v| src.string(v))
            .collect::<Result<Vec<_>, _>>()?;
        if found != want {
            return Err(src.error_at(
                dofs_value.offset,
                format!("the DOFs of `{}` are {want:?}", body.joints[i].name),
            ));
        }
    }
    Ok(())
}

fn read_dofs(src: &Source, value: &Value, body: &mut Body) -> Result<(), ExportError> {
    let items = src.array(value)?;
    if items.len() != body.dofs.len() {
        return Err(src.error_at(
            value.offset,
            format!(
                "expected the {} DOFs of the gestus body, found {}",
                body.dofs.len(),
                items.len()
            ),
        ));
    }
    for (i, item) in items.iter().enumerate() {
        let obj = Obj::new(src, item, "a DOF")?;
        obj.only(&["name", "joint", "axis", "min", "max", "rest", "anatomical"])?;
        let name_value = obj.get("name")?;
        let name = src.string(name_value)?;
        let dof = &mut body.dofs[i];
        if name != dof.name {
            return Err(src.error_at(
                name_value.offset,
                format!(
                    "expected DOF `{}` at position {i}, found `{name}`",
                    dof.name
                ),
            ));
        }
        if let Some(axis_value) = obj.opt("axis") {
            let axis = src.vec3(axis_value)?;
            if (axis - dof.axis.into_inner()).norm() > 1e-9 {
                return Err(src.error_at(
                    axis_value.offset,
                    format!(
                        "the axis of `{}` is fixed by the body: [{}, {}, {}]",
                        dof.name, dof.axis.x, dof.axis.y, dof.axis.z
                    ),
                ));
            }
        }
        let min = src.number(obj.get("min")?)?;
        let max_value = obj.get("max")?;
        let max = src.number(max_value)?;
        if min > max {
            return Err(src.error_at(
                max_value.offset,
                format!("`max` ({max}) is below `min` ({min})"),
            ));
        }
        dof.min = min;
        dof.max = max;
        if let Some(rest) = obj.opt("rest") {
            dof.rest = src.number(rest)?;
        }
        if let Some(a) = obj.opt("anatomical") {
            src.string(a)?;
        }
    }
    Ok(())
}

/// Converts a parsed value to a serde_json value (for serde-derived types).
fn to_serde(v: &Value) -> serde_json::Value {
    match &v.kind {
        Kind::Null => serde_json::Value::Null,
        Kind::Bool(b) => serde_json::Value::Bool(*b),
        Kind::Number(x) => serde_json::Number::from_f64(*x)
            .map_or(serde_json::Value::Null, serde_json::Value::Number),
        Kind::String(s) => serde_json::Value::String(s.clone()),
        Kind::Array(a) => serde_json::Value::Array(a.iter().map(to_serde).collect()),
        Kind::Object(m) => {
            serde_json::Value::Object(m.iter().map(|(k, _, v)| (k.clone(), to_serde(v))).collect())
        }
    }
}

/// An object being read, for member look-ups with positioned errors.
struct Obj<'s, 'v> {
    src: &'s Source<'s>,
    members: &'v [(String, usize, Value)],
    offset: usize,
    what: &'static str,
}

impl<'s, 'v> Obj<'s, 'v> {
    fn new(src: &'s Source<'s>, v: &'v Value, what: &'static str) -> Result<Self, ExportError> {
        match &v.kind {
            Kind::Object(members) => Ok(Obj {
                src,
                members,
                offset: v.offset,
                what,
            }),
            other => Err(src.error_at(
                v.offset,
                format!("expected {what} (an object), found {}", other.describe()),
            )),
        }
    }

    fn opt(&self, key: &str) -> Option<&'v Value> {
        self.members
            .iter()
            .find(|(k, _, _)| k == key)
            .map(|(_, _, v)| v)
    }

    fn get(&self, key: &str) -> Result<&'v Value, ExportError> {
        self.opt(key).ok_or_else(|| {
            self.src.error_at(
                self.offset,
                format!("{} lacks the member `{key}`", self.what),
            )
        })
    }

    /// Refuses members other than `known` (catches misspelt names).
    fn only(&self, known: &[&str]) -> Result<(), ExportError> {
        for (k, offset, _) in self.members {
            if !known.contains(&k.as_str()) {
                return Err(self.src.error_at(
                    *offset,
                    format!(
                        "unknown member `{k}` in {} (expected one of {known:?})",
                        self.what
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl Source<'_> {
    fn number(&self, v: &Value) -> Result<f64, ExportError> {
        match v.kind {
            Kind::Number(x) => Ok(x),
            ref other => Err(self.error_at(
                v.offset,
                format!("expected a number, found {}", other.describe()),
            )),
        }
    }

    fn string<'v>(&self, v: &'v Value) -> Result<&'v str, ExportError> {
        match &v.kind {
            Kind::String(s) => Ok(s),
            other => Err(self.error_at(
                v.offset,
                format!("expected a string, found {}", other.describe()),
            )),
        }
    }

    fn array<'v>(&self, v: &'v Value) -> Result<&'v [Value], ExportError> {
        match &v.kind {
            Kind::Array(a) => Ok(a),
            other => Err(self.error_at(
                v.offset,
                format!("expected an array, found {}", other.describe()),
            )),
        }
    }

    fn vec3(&self, v: &Value) -> Result<Vector3<f64>, ExportError> {
        let items = self.array(v)?;
        if items.len() != 3 {
            return Err(self.error_at(
                v.offset,
                format!(
                    "expected three numbers [x, y, z], found {} values",
                    items.len()
                ),
            ));
        }
        Ok(Vector3::new(
            self.number(&items[0])?,
            self.number(&items[1])?,
            self.number(&items[2])?,
        ))
    }
}
