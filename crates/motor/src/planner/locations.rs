//! Where the wrist must be for one arm's constraints.

use gestus_plan::{ConstraintKind, Movement, TimedConstraint};
use nalgebra::Vector3;

use super::settings::MotorPlanSettings;

/// Where the wrist must be.
#[derive(Debug, Clone)]
pub(super) enum Location {
    Static {
        point: Vector3<f64>,
        start: f64,
        end: f64,
    },
    Move {
        movement: Movement,
        start: f64,
        end: f64,
        group: u32,
    },
}

impl Location {
    pub(super) fn start(&self) -> f64 {
        match self {
            Location::Static { start, .. } | Location::Move { start, .. } => *start,
        }
    }
    /// The first point the wrist must be at, if the location names one.
    pub(super) fn first_point(&self) -> Option<Vector3<f64>> {
        match self {
            Location::Static { point, .. } => Some(*point),
            Location::Move { movement, .. } => movement.start_point(),
        }
    }
}

/// Where the wrist must be for one arm's constraints, in time order: hand
/// locations, movements, and for pointing without a location of its own
/// the point [`pointing_location`] chooses.
pub(super) fn arm_locations(
    constraints: &[&TimedConstraint],
    shoulder: Vector3<f64>,
    arm_length: f64,
    s: &MotorPlanSettings,
) -> Vec<Location> {
    let mut locations: Vec<Location> = Vec::new();
    for c in constraints {
        match &c.kind {
            ConstraintKind::HandLocation(p) => locations.push(Location::Static {
                point: *p,
                start: c.window.start,
                end: c.window.end,
            }),
            ConstraintKind::Movement(m) if !matches!(m, Movement::Chop { .. }) => {
                locations.push(Location::Move {
                    movement: m.clone(),
                    start: c.window.start,
                    end: c.window.end,
                    group: c.group,
                })
            }
            _ => {}
        }
    }
    // Pointing needs to know whether a location overlaps.
    let mut pointing = Vec::new();
    for c in constraints {
        if let ConstraintKind::PointAt(target) = &c.kind {
            if static_location_at(&locations, c.window.start).is_none() {
                pointing.push(Location::Static {
                    point: pointing_location(target, shoulder, arm_length, s.pointing_reach),
                    start: c.window.start,
                    end: c.window.end,
                });
            }
        }
    }
    locations.extend(pointing);
    locations.sort_by(|x, y| x.start().total_cmp(&y.start()));
    locations
}

/// The hand location held at `t`, if any.
pub(super) fn static_location_at(locations: &[Location], t: f64) -> Option<Vector3<f64>> {
    locations.iter().find_map(|l| match l {
        Location::Static { point, start, end } if *start <= t + 1e-9 && t <= *end + 1e-9 => {
            Some(*point)
        }
        _ => None,
    })
}

/// Where a pointing arm puts its wrist: `reach` arm lengths out along
/// shoulder → target, or short of a near target.
pub(super) fn pointing_location(
    target: &Vector3<f64>,
    shoulder: Vector3<f64>,
    arm_length: f64,
    reach: f64,
) -> Vector3<f64> {
    let d = target - shoulder;
    let dist = d.norm();
    let out = (reach * arm_length).min((dist - 0.2).max(0.2));
    shoulder + d.try_normalize(1e-9).unwrap_or(Vector3::z()) * out
}
