//! Settings of the animation queue.

use gestus_trajectory::ComposeOptions;

use crate::bdjp::BDJP_BOUND;

/// Settings of the queue.
#[derive(Debug, Clone, PartialEq)]
pub struct QueueSettings {
    /// BDJP bound on the wrist's deviation from the straight path, metres.
    pub bdjp_bound: f64,
    pub compose: ComposeOptions,
    /// Longest blend of a joint-space take-over, seconds.
    pub joint_blend: f64,
    /// A tracking frame counts as unreachable when the wrist stays farther
    /// than this from its goal, metres …
    pub unreachable_distance: f64,
    /// … or the hand's orientation farther than this, radians.
    pub unreachable_angle: f64,
    /// Fastest a tracked arm DOF may turn, rad/s: where the IK's solution
    /// jumps (an orientation turning unreachable at a limit, a descent
    /// landing on another branch) the arm moves there at this speed instead
    /// of in one frame, whatever the frame rate.
    pub max_joint_speed: f64,
    /// Drive each clavicle's elevation by its humerus's elevation
    /// ([`crate::rhythm::ShoulderRhythm`]) instead of leaving it to the IK,
    /// the hand's orientation yielding near the joint limits
    /// ([`crate::ik::OrientationYield`]). Off by default: with it, forearms
    /// pass through the torso on joint-space moves from and to rest
    /// (docs/motor.md, "Posture").
    pub shoulder_rhythm: bool,
    /// Keep each arm's elbow, forearm and hand out of the body's capsules
    /// and the other arm ([`crate::clearance`]) through the IK's null space.
    pub clearance: bool,
}

impl Default for QueueSettings {
    fn default() -> Self {
        QueueSettings {
            bdjp_bound: BDJP_BOUND,
            // Order 5 with 3 control points per stroke: with the trajectory
            // crate's defaults (order 4, 4 points) a take-over's lead-in
            // bends in a tight hook (C2, but jerk spikes of ~10⁴ m/s³) that
            // 120 fps under-samples: LDJ changed by 0.2–0.5 between 120 and
            // 240 fps on our take-over cases, by 0.02–0.07 with these.
            compose: ComposeOptions {
                order: 5,
                points_per_stroke: 3,
                ..ComposeOptions::default()
            },
            joint_blend: 0.25,
            unreachable_distance: 1e-3,
            unreachable_angle: 2f64.to_radians(),
            // 8 rad/s (458°/s) per DOF: the fastest joint (its DOFs composed)
            // then turns at 949°/s over the examples and the MURML corpus at
            // 60/120/240 fps, under the 1000°/s of LIFELIKE.md check 15; the
            // examples' tracking peaks at 5 rad/s and never meets it.
            max_joint_speed: 8.0,
            shoulder_rhythm: false,
            clearance: true,
        }
    }
}
