//! The binary chunk being filled and the glTF JSON objects that point into
//! it. Accessor data goes into the chunk as raw little-endian slices (one
//! copy of the whole array, no per-value conversion), which is what glTF
//! stores: on little-endian machines the in-memory `f32`/`u16`/`u8` arrays
//! are already the file's bytes.

use std::io::{self, Write};

use gltf_json as json;
use json::validation::Checked::Valid;
use json::validation::USize64;

use crate::spill::ChannelStore;

/// Plain numbers that glTF stores as little-endian arrays.
pub trait Component: bytemuck::Pod {
    const TYPE: json::accessor::ComponentType;
    fn to_le(self) -> Self;
}

impl Component for f32 {
    const TYPE: json::accessor::ComponentType = json::accessor::ComponentType::F32;
    fn to_le(self) -> Self {
        f32::from_bits(self.to_bits().to_le())
    }
}

impl Component for u16 {
    const TYPE: json::accessor::ComponentType = json::accessor::ComponentType::U16;
    fn to_le(self) -> Self {
        u16::to_le(self)
    }
}

impl Component for u32 {
    const TYPE: json::accessor::ComponentType = json::accessor::ComponentType::U32;
    fn to_le(self) -> Self {
        u32::to_le(self)
    }
}

impl Component for u8 {
    const TYPE: json::accessor::ComponentType = json::accessor::ComponentType::U8;
    fn to_le(self) -> Self {
        self
    }
}

/// The JSON document and the binary chunk it describes.
pub struct Builder {
    pub root: json::Root,
    pub bin: Vec<u8>,
    /// Bytes of the chunk after `bin` that views point to but that are not
    /// in memory ([`Builder::reserved_accessor`]): written from elsewhere.
    pub reserved: usize,
    buffer: json::Index<json::Buffer>,
}

impl Default for Builder {
    fn default() -> Self {
        Builder::new()
    }
}

impl Builder {
    pub fn new() -> Self {
        let mut root = json::Root::default();
        let buffer = root.push(json::Buffer {
            byte_length: USize64(0),
            extensions: Default::default(),
            extras: Default::default(),
            name: None,
            uri: None,
        });
        Builder {
            root,
            bin: Vec::new(),
            reserved: 0,
            buffer,
        }
    }

    /// Appends `values` as little-endian bytes (4-byte aligned, as every
    /// accessor needs) and returns the buffer view over them.
    pub fn view<T: Component>(
        &mut self,
        values: &[T],
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::buffer::View> {
        debug_assert_eq!(
            self.reserved, 0,
            "in-memory views come before reserved ones"
        );
        let padded = self.bin.len().next_multiple_of(4);
        self.bin.resize(padded, 0);
        let offset = self.bin.len();
        if cfg!(target_endian = "little") {
            self.bin.extend_from_slice(bytemuck::cast_slice(values));
        } else {
            let swapped: Vec<T> = values.iter().map(|v| v.to_le()).collect();
            self.bin.extend_from_slice(bytemuck::cast_slice(&swapped));
        }
        let byte_length = self.bin.len() - offset;
        self.push_view(offset, byte_length, target)
    }

    fn push_view(
        &mut self,
        offset: usize,
        byte_length: usize,
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::buffer::View> {
        self.root.push(json::buffer::View {
            buffer: self.buffer,
            byte_length: USize64::from(byte_length),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            extensions: Default::default(),
            extras: Default::default(),
            name: None,
            target: target.map(Valid),
        })
    }

    /// An accessor of `count` `type_` elements of `T` whose bytes are not
    /// in memory: they follow `bin` (after every earlier reserved
    /// accessor's) and are written by the caller. Returns the accessor and
    /// the offset of its bytes from the end of `bin`. `bounds` are the
    /// per-component minimum and maximum, when the accessor carries them.
    pub fn reserved_accessor<T: Component>(
        &mut self,
        count: usize,
        type_: json::accessor::Type,
        bounds: Option<(Vec<f64>, Vec<f64>)>,
    ) -> (json::Index<json::Accessor>, usize) {
        if self.reserved == 0 {
            let padded = self.bin.len().next_multiple_of(4);
            self.bin.resize(padded, 0);
        }
        let at = self.reserved;
        let byte_length = count * type_.multiplicity() * std::mem::size_of::<T>();
        let view = self.push_view(self.bin.len() + at, byte_length, None);
        self.reserved += byte_length.next_multiple_of(4);
        let bounds = bounds.map(|(lo, hi)| (bounds_json::<T>(lo), bounds_json::<T>(hi)));
        (self.push_accessor::<T>(view, count, type_, bounds), at)
    }

    fn push_accessor<T: Component>(
        &mut self,
        view: json::Index<json::buffer::View>,
        count: usize,
        type_: json::accessor::Type,
        bounds: Option<(json::Value, json::Value)>,
    ) -> json::Index<json::Accessor> {
        let (min, max) = bounds.unzip();
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Valid(json::accessor::GenericComponentType(T::TYPE)),
            extensions: Default::default(),
            extras: Default::default(),
            type_: Valid(type_),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// An accessor of `type_` elements over `values` (whose length must be
    /// a multiple of the type's component count), with min/max when asked.
    pub fn accessor<T: Component + Into<f64>>(
        &mut self,
        values: &[T],
        type_: json::accessor::Type,
        target: Option<json::buffer::Target>,
        bounds: bool,
    ) -> json::Index<json::Accessor> {
        let dims = type_.multiplicity();
        let view = self.view(values, target);
        let bounds = bounds.then(|| {
            let mut lo = vec![f64::MAX; dims];
            let mut hi = vec![f64::MIN; dims];
            for chunk in values.chunks_exact(dims) {
                for (k, v) in chunk.iter().enumerate() {
                    let v: f64 = (*v).into();
                    lo[k] = lo[k].min(v);
                    hi[k] = hi[k].max(v);
                }
            }
            (bounds_json::<T>(lo), bounds_json::<T>(hi))
        });
        self.push_accessor::<T>(view, values.len() / dims, type_, bounds)
    }

    /// Triangle indices, 16-bit where the vertex count allows.
    pub fn indices(
        &mut self,
        triangles: &[[u32; 3]],
        vertex_count: usize,
    ) -> json::Index<json::Accessor> {
        let flat: &[u32] = bytemuck::cast_slice(triangles);
        let target = Some(json::buffer::Target::ElementArrayBuffer);
        if vertex_count <= u16::MAX as usize {
            let short: Vec<u16> = flat.iter().map(|&i| i as u16).collect();
            self.accessor(&short, json::accessor::Type::Scalar, target, false)
        } else {
            self.accessor(flat, json::accessor::Type::Scalar, target, false)
        }
    }

    /// The document and chunk as one `.glb` file, with `extras` as the
    /// document's `extras` when given (nothing may be reserved).
    pub fn finish(self, extras: Option<serde_json::Value>) -> Result<Vec<u8>, String> {
        let mut out = Vec::new();
        self.finish_into(extras, &mut Vec::new(), &mut out)
            .map_err(|e| e.to_string())?;
        Ok(out)
    }

    /// Writes the `.glb` file to `out`: the document (with `extras` when
    /// given), then the binary chunk, its reserved part from `reserved`
    /// (which holds [`Builder::reserved`] bytes). The same bytes as
    /// `gestus_avatar::document::glb_container` makes of the whole chunk.
    pub fn finish_into<S: ChannelStore, W: Write>(
        mut self,
        extras: Option<serde_json::Value>,
        reserved: &mut S,
        out: &mut W,
    ) -> io::Result<()> {
        let bin_length = self.bin.len() + self.reserved;
        self.root.buffers[0].byte_length = USize64::from(bin_length);
        let json_text = match extras {
            None => json::serialize::to_string(&self.root).map_err(io::Error::other)?,
            Some(extras) => {
                let mut value = serde_json::to_value(&self.root).map_err(io::Error::other)?;
                value["extras"] = extras;
                serde_json::to_string(&value).map_err(io::Error::other)?
            }
        };
        let mut json_bytes = json_text.into_bytes();
        while !json_bytes.len().is_multiple_of(4) {
            json_bytes.push(b' ');
        }
        let padding = bin_length.next_multiple_of(4) - bin_length;
        let padded_bin = bin_length + padding;
        let has_bin = padded_bin > 0;
        let total = 12 + 8 + json_bytes.len() + if has_bin { 8 + padded_bin } else { 0 };
        let mut head = Vec::with_capacity(28);
        head.extend_from_slice(b"glTF");
        head.extend_from_slice(&2u32.to_le_bytes());
        head.extend_from_slice(&(total as u32).to_le_bytes());
        head.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
        head.extend_from_slice(b"JSON");
        out.write_all(&head)?;
        out.write_all(&json_bytes)?;
        if has_bin {
            out.write_all(&(padded_bin as u32).to_le_bytes())?;
            out.write_all(b"BIN\0")?;
            out.write_all(&self.bin)?;
            if self.reserved > 0 {
                reserved.append_to(self.reserved as u64, out)?;
            }
            out.write_all(&[0u8; 3][..padding])?;
        }
        out.flush()
    }
}

/// Accessor bounds as glTF writes them: integer components as integers,
/// floats as their single-precision value.
fn bounds_json<T: Component>(v: Vec<f64>) -> json::Value {
    let items: Vec<json::Value> = v
        .into_iter()
        .map(|x| {
            if T::TYPE == json::accessor::ComponentType::F32 {
                json::Value::from(x as f32)
            } else {
                json::Value::from(x as u64)
            }
        })
        .collect();
    json::Value::from(items)
}
