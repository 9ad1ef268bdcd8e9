//! BVH (Biovision hierarchy): the skeleton as nested joints with offsets,
//! then one line of channel values per frame.
//!
//! Conventions of the files gestus writes (docs/formats.md):
//! - lengths in metres, angles in degrees, Y up, the agent facing +Z;
//! - the root has six channels, `Xposition Yposition Zposition` (its world
//!   position; its OFFSET is 0 0 0, so readers that add the offset and those
//!   that replace it agree) and three rotations;
//! - every other joint has three rotation channels; joints without children
//!   carry an `End Site` (fingertips, head top, toe tips);
//! - each joint lists its rotations in the order of its DOFs, each DOF's axis
//!   rounded to the nearest coordinate axis, completed by the remaining axes
//!   in X, Y, Z order (the shoulder: `Xrotation Zrotation Yrotation`). When
//!   the DOF axes are coordinate axes, as for all built-in joints except the
//!   thumb bases, each channel *is* a joint angle (negated where the axis is
//!   −X, −Y or −Z), so the curves have no gimbal artefacts and reading the
//!   file back gives the DOF values exactly. Other joints get the Euler angles
//!   of their rotation in that order, kept continuous from frame to frame.

mod onto_body;
mod read;
mod write;

pub use read::{BvhFile, BvhJoint, Channel};
pub use write::{encode, write, FrameWriter};

use std::path::Path;

use gestus_body::{Body, DofId, JointId};
use gestus_clip::Clip;

use crate::error::{ExportError, Source};
use crate::rotation::Axis;

/// Reads BVH text onto the built-in body; `path` names the file in errors.
pub fn decode(text: &str, path: &Path) -> Result<Clip, ExportError> {
    let src = Source { path, text };
    let file = read::parse_source(&src)?;
    onto_body::to_clip(&file, &src)
}

/// Parses BVH text as it is (any skeleton); `path` names the file in errors.
pub fn parse(text: &str, path: &Path) -> Result<BvhFile, ExportError> {
    read::parse_source(&Source { path, text })
}

/// How one joint's rotation is written as three BVH rotation channels.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Layout {
    /// Channel order: intrinsic, R = R(order[0]) R(order[1]) R(order[2]).
    pub order: [Axis; 3],
    /// When every DOF lies along a distinct coordinate axis: per channel,
    /// the DOF it carries and the sign (channel = sign · DOF angle), or
    /// `None` for an axis no DOF uses (always 0).
    pub direct: Option<[Option<(DofId, f64)>; 3]>,
}

/// The rotation channel layout of a joint (see the module docs).
pub(crate) fn layout(body: &Body, joint: JointId) -> Layout {
    let dofs = body.joints[joint].dofs.clone();
    let mut order: Vec<Axis> = Vec::with_capacity(3);
    let mut direct = true;
    let mut map: [Option<(DofId, f64)>; 3] = [None; 3];
    for d in dofs {
        let axis = body.dofs[d].axis.into_inner();
        let (nearest, sign) = match Axis::along(&axis) {
            Some(found) => found,
            None => {
                direct = false;
                let k = (0..3)
                    .max_by(|&a, &b| axis[a].abs().total_cmp(&axis[b].abs()))
                    .unwrap_or(0);
                (Axis::ALL[k], axis[k].signum())
            }
        };
        if order.contains(&nearest) || order.len() == 3 {
            // Two DOFs round to the same axis: no per-DOF channel order.
            return Layout {
                order: [Axis::Z, Axis::X, Axis::Y],
                direct: None,
            };
        }
        map[order.len()] = Some((d, sign));
        order.push(nearest);
    }
    for a in Axis::ALL {
        if !order.contains(&a) {
            order.push(a);
        }
    }
    Layout {
        order: [order[0], order[1], order[2]],
        direct: direct.then_some(map),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_layouts_follow_the_dofs() {
        let body = Body::default();
        let id = |n: &str| body.joint_id(n).unwrap();
        let shoulder = layout(&body, id("l_shoulder"));
        assert_eq!(shoulder.order, [Axis::X, Axis::Z, Axis::Y]);
        let map = shoulder.direct.unwrap();
        // Left shoulder flexion turns about −X, abduction about +Z.
        assert_eq!(
            map[0],
            Some((body.dof_id("l_shoulder_flexion").unwrap(), -1.0))
        );
        assert_eq!(
            map[1],
            Some((body.dof_id("l_shoulder_abduction").unwrap(), 1.0))
        );
        let root = layout(&body, 0);
        assert_eq!(root.order, [Axis::Y, Axis::X, Axis::Z]);
        let elbow = layout(&body, id("r_elbow"));
        assert_eq!(elbow.order, [Axis::X, Axis::Y, Axis::Z]);
        assert_eq!(elbow.direct.unwrap()[1], None);
        // The thumb base's abduction axis is oblique: Euler angles instead.
        let thumb = layout(&body, id("l_thumb1"));
        assert!(thumb.direct.is_none());
        let direct = (0..body.joints.len())
            .filter(|&j| layout(&body, j).direct.is_some())
            .count();
        assert_eq!(direct, body.joints.len() - 2);
    }
}
