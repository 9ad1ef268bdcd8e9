//! The goal of one arm's IK: the wrist centre's position and the hand's
//! orientation (a whole frame, one direction, or free).

use nalgebra::{Matrix3, Vector3};

use crate::arm::ArmModel;

/// What the hand's orientation must be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OrientationGoal {
    /// Position only.
    Free,
    /// The whole wrist frame (world rotation of the wrist joint).
    Frame(Matrix3<f64>),
    /// One direction fixed in the wrist frame (`local`) must point along
    /// `world`; rotation about it is free.
    Direction {
        local: Vector3<f64>,
        world: Vector3<f64>,
    },
}

/// A goal for the wrist: its centre's position and the hand's orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmGoal {
    pub position: Vector3<f64>,
    pub orientation: OrientationGoal,
}

impl ArmGoal {
    /// Only the wrist centre's position.
    pub fn position(position: Vector3<f64>) -> ArmGoal {
        ArmGoal {
            position,
            orientation: OrientationGoal::Free,
        }
    }

    /// Position and a whole wrist frame.
    pub fn frame(position: Vector3<f64>, rotation: Matrix3<f64>) -> ArmGoal {
        ArmGoal {
            position,
            orientation: OrientationGoal::Frame(rotation),
        }
    }

    /// Position plus palm normal and/or extended-finger direction (what
    /// HamNoSys gives). With both, the finger direction is met exactly and
    /// the palm normal as nearly as a palm perpendicular to it allows.
    pub fn hand<const N: usize>(
        model: &ArmModel<N>,
        position: Vector3<f64>,
        palm: Option<Vector3<f64>>,
        finger: Option<Vector3<f64>>,
    ) -> ArmGoal {
        ArmGoal {
            position,
            orientation: hand_orientation(model, palm, finger),
        }
    }

    pub(super) fn is_finite(&self) -> bool {
        let v = |x: &Vector3<f64>| x.iter().all(|c| c.is_finite());
        v(&self.position)
            && match &self.orientation {
                OrientationGoal::Free => true,
                OrientationGoal::Frame(r) => r.iter().all(|c| c.is_finite()),
                OrientationGoal::Direction { local, world } => v(local) && v(world),
            }
    }
}

/// The orientation goal for a palm normal and/or extended-finger direction.
pub fn hand_orientation<const N: usize>(
    model: &ArmModel<N>,
    palm: Option<Vector3<f64>>,
    finger: Option<Vector3<f64>>,
) -> OrientationGoal {
    let unit = |v: Option<Vector3<f64>>| v.and_then(|v| v.try_normalize(1e-9));
    match (unit(palm), unit(finger)) {
        (None, None) => OrientationGoal::Free,
        (Some(n), None) => OrientationGoal::Direction {
            local: model.palm,
            world: n,
        },
        (n, Some(f)) => {
            let n = n.and_then(|n| (n - f * n.dot(&f)).try_normalize(1e-6));
            match n {
                None => OrientationGoal::Direction {
                    local: model.finger,
                    world: f,
                },
                Some(n) => OrientationGoal::Frame(frame_from_directions(
                    &model.finger,
                    &model.palm,
                    &f,
                    &n,
                )),
            }
        }
    }
}

/// The rotation taking the orthonormal pair (f0, n0) onto (f, n).
fn frame_from_directions(
    f0: &Vector3<f64>,
    n0: &Vector3<f64>,
    f: &Vector3<f64>,
    n: &Vector3<f64>,
) -> Matrix3<f64> {
    let m0 = Matrix3::from_columns(&[*f0, *n0, f0.cross(n0)]);
    let m = Matrix3::from_columns(&[*f, *n, f.cross(n)]);
    m * m0.transpose()
}
