//! Wrist goals beyond the arm's reach, moved onto it before the paths are
//! formed.
//!
//! A point farther from the shoulder than the arm reaches is moved toward
//! the shoulder onto the sphere of [`REACH`] arm lengths; points within it
//! stay. The paths are then formed through the moved points with the
//! plan's timing, so the hand keeps moving on time where it cannot go as
//! far as written (as people make a gesture smaller where they cannot
//! reach), and the two arms of a two-handed gesture keep their phases: an
//! arm tracking a goal beyond reach stops at the edge of its workspace and
//! moves again only when the goal comes back, out of step with the other
//! arm. Mirror images stay mirror images (each arm about its own shoulder).

use nalgebra::Vector3;

use gestus_plan::Movement;

use super::locations::Location;

/// The fraction of the arm's length (shoulder to wrist centre) a moved
/// goal lies at: the elbow then stays bent by about 16°, away from the
/// straight arm's singularity, where the IK's solution turns fast.
pub(super) const REACH: f64 = 0.98;

/// Moves every point of `locations` beyond `REACH · arm_length` from
/// `shoulder` onto that sphere; returns how far the farthest point moved
/// (metres, 0 when none did).
pub(super) fn into_reach(
    locations: &mut [Location],
    shoulder: Vector3<f64>,
    arm_length: f64,
) -> f64 {
    let radius = REACH * arm_length;
    let mut most = 0.0f64;
    let mut clamp = |p: &mut Vector3<f64>| {
        let d = *p - shoulder;
        let distance = d.norm();
        if distance > radius {
            *p = shoulder + d * (radius / distance);
            most = most.max(distance - radius);
        }
    };
    for l in locations.iter_mut() {
        match l {
            Location::Static { point, .. } => clamp(point),
            Location::Move { movement, .. } => match movement {
                Movement::Linear { start, end } => {
                    start.iter_mut().for_each(&mut clamp);
                    clamp(end);
                }
                Movement::Curve {
                    start, end, via, ..
                }
                | Movement::Via { start, via, end } => {
                    start.iter_mut().for_each(&mut clamp);
                    via.iter_mut().for_each(&mut clamp);
                    clamp(end);
                }
                Movement::Chop { .. } => {}
            },
        }
    }
    most
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_beyond_reach_move_onto_it_and_the_rest_stay() {
        let shoulder = Vector3::new(0.2, 1.4, 0.0);
        let near = Vector3::new(0.2, 1.1, 0.2);
        let far = Vector3::new(0.2, 1.4, 1.0);
        let mut locations = vec![
            Location::Static {
                point: near,
                start: 0.0,
                end: 1.0,
            },
            Location::Move {
                movement: Movement::Linear {
                    start: Some(near),
                    end: far,
                },
                start: 1.0,
                end: 2.0,
                group: 0,
            },
        ];
        let moved = into_reach(&mut locations, shoulder, 0.58);
        assert!((moved - (1.0 - 0.98 * 0.58)).abs() < 1e-12, "{moved}");
        let Location::Static { point, .. } = &locations[0] else {
            panic!()
        };
        assert_eq!(*point, near);
        let Location::Move {
            movement: Movement::Linear { start, end },
            ..
        } = &locations[1]
        else {
            panic!()
        };
        assert_eq!(*start, Some(near));
        assert!(((end - shoulder).norm() - 0.98 * 0.58).abs() < 1e-12);
        // Straight toward the shoulder.
        assert!(
            (end - shoulder)
                .normalize()
                .dot(&(far - shoulder).normalize())
                > 1.0 - 1e-12
        );
    }
}
