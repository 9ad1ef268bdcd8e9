//! glTF 2.0 binary (`.glb`): one node per joint (named after it, its rest
//! translation the joint offset, so the node tree is the skeleton), the
//! skeleton as a glTF skin over those nodes, one smooth skinned body mesh
//! on a node of its own, and one animation with a rotation channel per
//! joint that has DOFs and a translation channel for the root (LINEAR, key
//! times in seconds). Metres, +Y up, the figure faces +Z.

pub mod builder;
mod frames;
pub mod mannequin;
pub mod notes;
pub mod shapes;
pub mod skin;

use std::collections::BTreeMap;

use gestus_body::{Body, Pose};
use gestus_clip::{Clip, ClipHead};
use gltf_json as json;
use json::validation::Checked::Valid;
use nalgebra::UnitQuaternion;

use crate::error::ExportError;
use builder::Builder;
pub use frames::FrameWriter;
use mannequin::Material;

fn encode_error(message: impl Into<String>) -> ExportError {
    ExportError::Encode {
        format: "glTF",
        message: message.into(),
    }
}

/// Writes the clip as a `.glb` file.
pub fn encode(clip: &Clip) -> Result<Vec<u8>, ExportError> {
    encode_with_extras(clip, None)
}

/// Writes the clip as a `.glb` file whose document `extras` are `extras`
/// (gestus puts `{"gestus": ViewerNotes::to_json(..)}` there, for the viewer).
pub fn encode_with_extras(
    clip: &Clip,
    extras: Option<serde_json::Value>,
) -> Result<Vec<u8>, ExportError> {
    let mut writer = FrameWriter::new(&ClipHead::of(clip), Vec::new())?;
    for f in &clip.frames {
        writer.frame(f)?;
    }
    let mut out = Vec::new();
    writer.finish(extras, &mut out)?;
    Ok(out)
}

/// The document of a clip of `frames` frames whose first is `first`: the
/// mesh, skin and nodes in memory, the animation's accessors reserved
/// (in the order [`frames::channel_offsets`] lays them out).
fn document(
    body: &Body,
    first: Option<&Pose>,
    fps: f64,
    frames: usize,
) -> Result<Builder, ExportError> {
    let mut b = Builder::new();
    b.root.asset = json::Asset {
        copyright: None,
        extensions: Default::default(),
        extras: Default::default(),
        generator: Some(format!("gestus {}", env!("CARGO_PKG_VERSION"))),
        min_version: None,
        version: "2.0".into(),
    };

    let materials: BTreeMap<Material, json::Index<json::Material>> = Material::ALL
        .iter()
        .map(|&m| {
            let index = b.root.push(json::Material {
                name: Some(m.name().into()),
                pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                    base_color_factor: json::material::PbrBaseColorFactor(m.colour()),
                    metallic_factor: json::material::StrengthFactor(0.0),
                    roughness_factor: json::material::StrengthFactor(0.7),
                    ..Default::default()
                },
                ..Default::default()
            });
            (m, index)
        })
        .collect();

    let skinned = skin::build(body);
    let mesh = add_body_mesh(&mut b, &skinned, &materials);

    // Nodes: node i is joint i (parents have smaller indices); the skinned
    // mesh is a root node of its own after them (glTF 2.0, 5.25: a skinned
    // mesh's node transform is ignored, so it carries none).
    let children: Vec<Vec<json::Index<json::Node>>> = (0..body.joints.len())
        .map(|j| {
            body.children(j)
                .map(|c| json::Index::new(c as u32))
                .collect()
        })
        .collect();
    let rest_root = first.map_or(body.joints[0].offset, |f| f.root_position);
    for (j, joint) in body.joints.iter().enumerate() {
        let t = if j == 0 { rest_root } else { joint.offset };
        let first_rotation = first
            .map(|f| body.local_rotation(j, &f.q))
            .filter(|_| !joint.dofs.is_empty());
        b.root.push(json::Node {
            name: Some(joint.name.clone()),
            translation: Some([t.x as f32, t.y as f32, t.z as f32]),
            rotation: first_rotation.map(|q| json::scene::UnitQuaternion(quat32(&q))),
            children: Some(children[j].clone()).filter(|c| !c.is_empty()),
            ..Default::default()
        });
    }
    let ibm = skinned.inverse_bind_matrices();
    let ibm = b.accessor(
        bytemuck::cast_slice::<_, f32>(&ibm),
        json::accessor::Type::Mat4,
        None,
        false,
    );
    let skin = b.root.push(json::Skin {
        extensions: Default::default(),
        extras: Default::default(),
        inverse_bind_matrices: Some(ibm),
        joints: (0..body.joints.len())
            .map(|j| json::Index::new(j as u32))
            .collect(),
        name: Some("gestus skeleton".into()),
        skeleton: Some(json::Index::new(0)),
    });
    let body_node = b.root.push(json::Node {
        name: Some("body".into()),
        mesh: Some(mesh),
        skin: Some(skin),
        ..Default::default()
    });
    let scene = b.root.push(json::Scene {
        extensions: Default::default(),
        extras: Default::default(),
        name: Some("gestus".into()),
        nodes: vec![json::Index::new(0), body_node],
    });
    b.root.scene = Some(scene);

    if frames > 0 {
        add_animation(&mut b, body, fps, frames);
    }
    Ok(b)
}

/// The skinned body as one mesh, a primitive per material.
fn add_body_mesh(
    b: &mut Builder,
    skinned: &skin::SkinnedBody,
    materials: &BTreeMap<Material, json::Index<json::Material>>,
) -> json::Index<json::Mesh> {
    let array = Some(json::buffer::Target::ArrayBuffer);
    let mut primitives = Vec::with_capacity(skinned.primitives.len());
    for (material, p) in &skinned.primitives {
        use json::accessor::Type::{Vec3, Vec4};
        let pos = b.accessor(
            bytemuck::cast_slice::<_, f32>(&p.positions),
            Vec3,
            array,
            true,
        );
        let nor = b.accessor(
            bytemuck::cast_slice::<_, f32>(&p.normals),
            Vec3,
            array,
            false,
        );
        let joints = b.accessor(bytemuck::cast_slice::<_, u8>(&p.joints), Vec4, array, false);
        let weights = b.accessor(
            bytemuck::cast_slice::<_, f32>(&p.weights),
            Vec4,
            array,
            false,
        );
        let idx = b.indices(&p.triangles, p.positions.len());
        let mut attributes = BTreeMap::new();
        attributes.insert(Valid(json::mesh::Semantic::Positions), pos);
        attributes.insert(Valid(json::mesh::Semantic::Normals), nor);
        attributes.insert(Valid(json::mesh::Semantic::Joints(0)), joints);
        attributes.insert(Valid(json::mesh::Semantic::Weights(0)), weights);
        primitives.push(json::mesh::Primitive {
            attributes,
            extensions: Default::default(),
            extras: Default::default(),
            indices: Some(idx),
            material: Some(materials[material]),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        });
    }
    b.root.push(json::Mesh {
        extensions: Default::default(),
        extras: Default::default(),
        name: Some("body".into()),
        primitives,
        weights: None,
    })
}

fn quat32(q: &UnitQuaternion<f64>) -> [f32; 4] {
    let v = q.coords.map(|x| x as f32);
    let len = v.norm();
    // glTF stores (x, y, z, w); nalgebra's coords are (i, j, k, w).
    [v.x / len, v.y / len, v.z / len, v.w / len]
}

/// The animation: a sampler and channel per animated node, their keys
/// reserved in the chunk (times, the root's translations, then every
/// joint with DOFs in joint order: [`frames::channel_offsets`]).
fn add_animation(b: &mut Builder, body: &Body, fps: f64, frames: usize) {
    let last = frames::key_time(frames - 1, fps) as f64;
    let (input, _) = b.reserved_accessor::<f32>(
        frames,
        json::accessor::Type::Scalar,
        Some((vec![frames::key_time(0, fps) as f64], vec![last])),
    );
    let mut channels = Vec::new();
    let mut samplers = Vec::new();
    let mut add =
        |node: usize, path: json::animation::Property, output: json::Index<json::Accessor>| {
            let sampler = json::Index::new(samplers.len() as u32);
            samplers.push(json::animation::Sampler {
                extensions: Default::default(),
                extras: Default::default(),
                input,
                interpolation: Valid(json::animation::Interpolation::Linear),
                output,
            });
            channels.push(json::animation::Channel {
                sampler,
                target: json::animation::Target {
                    extensions: Default::default(),
                    extras: Default::default(),
                    node: json::Index::new(node as u32),
                    path: Valid(path),
                },
                extensions: Default::default(),
                extras: Default::default(),
            });
        };
    let (out, _) = b.reserved_accessor::<f32>(frames, json::accessor::Type::Vec3, None);
    add(0, json::animation::Property::Translation, out);
    for (j, joint) in body.joints.iter().enumerate() {
        if joint.dofs.is_empty() {
            continue;
        }
        let (out, _) = b.reserved_accessor::<f32>(frames, json::accessor::Type::Vec4, None);
        add(j, json::animation::Property::Rotation, out);
    }
    b.root.push(json::Animation {
        extensions: Default::default(),
        extras: Default::default(),
        channels,
        name: Some("gestus".into()),
        samplers,
    });
}
