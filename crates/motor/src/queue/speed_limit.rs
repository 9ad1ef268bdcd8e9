//! The joint speed limit of a tracked arm.

use crate::arm::{ArmBase, ArmQ};
use crate::ik::{ArmGoal, ArmIk};

/// Holds every DOF's change from `before` to `q` within `max_speed · dt`
/// and puts the wrist back on its goal's position from there (the hand's
/// orientation catches up over the next frames; the location comes first, as
/// in the IK); true when it had to. `dt` = 0 (the first frame) leaves `q`
/// alone.
pub(super) fn limit_speed(
    ik: &ArmIk<9>,
    base: &ArmBase,
    goal: &ArmGoal,
    before: &ArmQ<9>,
    q: &mut ArmQ<9>,
    dt: f64,
    max_speed: f64,
) -> bool {
    if dt <= 0.0 || !max_speed.is_finite() {
        return false;
    }
    let most = max_speed * dt;
    let clip = |q: &mut ArmQ<9>| {
        let mut clipped = false;
        for k in 0..9 {
            let d = q[k] - before[k];
            if d.abs() > most {
                q[k] = before[k] + most.copysign(d);
                clipped = true;
            }
        }
        if clipped {
            ik.constrain(q);
        }
        clipped
    };
    let limited = clip(q);
    if limited {
        ik.solve(base, &ArmGoal::position(goal.position), q, 0.0);
        // The wrist's correction stays within the limit too (what it leaves
        // is made up on the next frame).
        clip(q);
    }
    limited
}
