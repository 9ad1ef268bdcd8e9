//! The global solve: restarts from postures spread over the workspace when
//! the joint limits trap the descent.

use super::goal::{ArmGoal, OrientationGoal};
use super::{ArmIk, ForceLaw, IkReport};
use crate::arm::{ArmBase, ArmQ};

/// Arm postures the global solve restarts from, in degrees in the order of
/// the 7-DOF chain (shoulder flexion, abduction, rotation, elbow flexion,
/// pronation, wrist flexion, deviation): forward, overhead, sideways,
/// across the chest, up and out, a bent elbow at the side, behind. They
/// cover the workspace so that one of them lies in the basin of the goal's
/// posture when the limits trap the descent from the first start.
pub const RESTART_POSTURES_DEG: [[f64; 7]; 8] = [
    [90.0, 10.0, 0.0, 90.0, 0.0, 0.0, 0.0],
    [150.0, 20.0, 0.0, 30.0, 0.0, 0.0, 0.0],
    [20.0, 90.0, 0.0, 60.0, 0.0, 0.0, 0.0],
    [60.0, 60.0, -60.0, 100.0, 0.0, 0.0, 0.0],
    [60.0, 30.0, 60.0, 100.0, 0.0, 0.0, 0.0],
    [120.0, 120.0, 0.0, 90.0, 0.0, 0.0, 0.0],
    [0.0, 10.0, 0.0, 130.0, 0.0, 0.0, 0.0],
    [-30.0, 20.0, 0.0, 60.0, 0.0, 0.0, 0.0],
];

impl<const N: usize> ArmIk<N> {
    /// Solve from `q`, and when the limits trap that descent short of the
    /// goal, again from a fixed set of postures spread over the workspace
    /// (the clavicle DOFs keep their values from `q`). Keeps the first
    /// solution that reaches the goal, or else the one nearest to it.
    pub fn solve_global(&self, base: &ArmBase, goal: &ArmGoal, q: &mut ArmQ<N>) -> IkReport {
        if !goal.is_finite() {
            return self.solve(base, goal, q, 0.0);
        }
        self.constrain(q);
        // A start near the goal (tracking, small corrections) is tried
        // first, without ranking the restart postures.
        let start_error = self
            .error(&self.model.forward(base, q), goal)
            .weighted_norm();
        if start_error <= NEAR_START {
            let mut c = *q;
            let (report, _) = self.descend(base, goal, &mut c, true);
            if report.reached {
                *q = c;
                return report;
            }
        }
        // Candidates: the start and the restart postures, nearest to the
        // goal (in the task's weighted error) first.
        let offset = N - 7;
        let mut candidates: Vec<(f64, ArmQ<N>)> =
            Vec::with_capacity(RESTART_POSTURES_DEG.len() + 1);
        for i in 0..=RESTART_POSTURES_DEG.len() {
            let mut c = *q;
            if i > 0 {
                for (k, deg) in RESTART_POSTURES_DEG[i - 1].iter().enumerate() {
                    c[offset + k] = deg.to_radians();
                }
            }
            let e = self
                .error(&self.model.forward(base, &c), goal)
                .weighted_norm();
            candidates.push((e, c));
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        let weighted = |r: &IkReport| self.ranking(r);
        let mut tried: Vec<(ArmQ<N>, IkReport)> = Vec::with_capacity(candidates.len());
        // A solution that puts the arm into the body is kept only when no
        // other start reaches the goal outside it.
        let mut inside: Option<(f64, ArmQ<N>, IkReport)> = None;
        for (_, mut c) in candidates {
            let (report, _) = self.descend(base, goal, &mut c, true);
            if report.reached {
                let depth = self.clearance_cost(base, &c);
                if depth <= 0.0 {
                    *q = c;
                    return report;
                }
                if inside.as_ref().is_none_or(|(d, _, _)| depth < *d) {
                    inside = Some((depth, c, report));
                }
                continue;
            }
            tried.push((c, report));
        }
        if let Some((_, c, report)) = inside {
            *q = c;
            return report;
        }
        // Out of reach, or every start trapped: finish the most promising
        // descents and keep the nearest result.
        tried.sort_by(|a, b| {
            weighted(&a.1)
                .partial_cmp(&weighted(&b.1))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut best: Option<(ArmQ<N>, IkReport)> = None;
        for (mut c, _) in tried.into_iter().take(POLISHED) {
            let report = self.solve(base, goal, &mut c, 0.0);
            if best
                .as_ref()
                .is_none_or(|b| weighted(&report) < weighted(&b.1))
            {
                best = Some((c, report));
            }
            if report.reached {
                break;
            }
        }
        // The wrist not placed although the hand's turn was the problem:
        // place the wrist first (a position-only global solve), then turn
        // the hand as near as the place allows.
        let prioritised = matches!(self.settings.force, ForceLaw::Compliant { .. });
        let oriented = !matches!(goal.orientation, OrientationGoal::Free);
        if prioritised && oriented && best.as_ref().is_some_and(|b| b.1.position_error > PLACED) {
            let mut c = *q;
            let placed = self.solve_global(base, &ArmGoal::position(goal.position), &mut c);
            if placed.reached {
                let report = self.solve(base, goal, &mut c, 0.0);
                if best
                    .as_ref()
                    .is_none_or(|b| weighted(&report) < weighted(&b.1))
                {
                    best = Some((c, report));
                }
            }
        }
        match best {
            Some((c, report)) => {
                *q = c;
                report
            }
            None => self.solve(base, goal, q, 0.0),
        }
    }
}

impl<const N: usize> ArmIk<N> {
    /// How near a result came, for ranking the global solve's descents
    /// (smaller is nearer): the weighted error for the stacked law; the
    /// position first for the prioritised one (wrists within
    /// [`PLACED`] count as placed, and then the orientation decides).
    fn ranking(&self, r: &IkReport) -> (f64, f64) {
        let weighted = r
            .position_error
            .hypot(self.settings.orientation_length * r.angle_error);
        match self.settings.force {
            ForceLaw::Spring => (weighted, 0.0),
            ForceLaw::Compliant { .. } => {
                if r.position_error <= PLACED {
                    (0.0, r.angle_error)
                } else {
                    (r.position_error, r.angle_error)
                }
            }
        }
    }
}

/// A wrist this near its goal (metres) counts as placed when the global
/// solve ranks its descents.
const PLACED: f64 = 1e-4;

/// How many trapped descents the global solve finishes.
const POLISHED: usize = 3;

/// A start whose weighted error is below this (metres) is tried before the
/// restart postures are ranked.
const NEAR_START: f64 = 0.1;
