//! Preferred durations, met as far as the constraints allow.

use super::Plan;
use crate::schedule::describe::Owner;
use crate::schedule::difference::Solver;
use crate::schedule::timing::{Stretch, Tier};

/// How often the optimistic start is retried without the behaviours of a
/// conflict before the plain earliest times are used.
const OPTIMISTIC_TRIES: usize = 4;

impl Plan<'_> {
    /// Meets preferred durations as far as the constraints allow: the total of
    /// proportionally stretching behaviours first, then phases tier by tier,
    /// each fixed to the value of its feasible range nearest to its
    /// preference. Returns the earliest times (from the block start) of the
    /// system with all these durations fixed.
    /// `potential` is a solution of the system to start from.
    pub(super) fn prefer(&self, solver: Solver, potential: Vec<f64>) -> Vec<f64> {
        let count = self.block.behaviours.len();
        // One pass over the models: the totals of proportional behaviours,
        // and each tier's phases as (behaviour, from, to, preference).
        let mut totals: Vec<(usize, usize, usize, f64)> = Vec::new();
        let mut tiers: [Vec<(usize, usize, usize, f64)>; 4] = Default::default();
        for i in (0..count).filter(|&i| self.live[i]) {
            let model = &self.models[i];
            if model.stretch == Stretch::Rigid {
                continue;
            }
            let nodes = &self.nodes[i];
            if model.stretch == Stretch::Proportional {
                let total: f64 = model.phases.iter().map(|p| p.durations.pref).sum();
                if total > 0.0 {
                    totals.push((i, nodes.std[0], nodes.std[6], total));
                }
            }
            for p in &model.phases {
                let wish = (i, nodes.node(p.from), nodes.node(p.to), p.durations.pref);
                tiers[tier_rank(p.tier)].push(wish);
            }
        }
        let fixes = totals.len() + tiers.iter().map(Vec::len).sum::<usize>();
        let mut d = solver.into_fixing(potential, fixes);
        let mut scale = vec![1.0; count];
        for (i, start, end, total) in totals {
            scale[i] = d.fix_nearest(start, end, total) / total;
        }
        for tier in tiers {
            for (i, from, to, pref) in tier {
                d.fix_nearest(from, to, pref * scale[i]);
            }
        }
        d.earliest_from(0)
    }

    /// The earliest times with every phase at least as long as it prefers,
    /// where that is consistent (behaviours on a conflict keep only their
    /// minimum). Only the starting point of the fixing: the fixed values do
    /// not depend on it, but where it already holds a preference the fixing
    /// has nothing to move, so long chains of behaviours cost linear time.
    pub(super) fn optimistic_times(&self, solver: &Solver, owners: &[Owner]) -> Option<Vec<f64>> {
        let mut given_up = vec![false; self.block.behaviours.len()];
        // The behaviour whose preferred duration an edge stands for.
        let preferring = |e: &crate::schedule::difference::Edge| match owners[e.tag as usize] {
            Owner::Structure(i) if e.preferred > e.weight => Some(i),
            _ => None,
        };
        for _ in 0..OPTIMISTIC_TRIES {
            let cycle = match solver
                .longest_preferring(0, |e| preferring(e).is_some_and(|i| !given_up[i]))
            {
                Ok(times) => return Some(times),
                Err(cycle) => cycle,
            };
            let on_cycle: Vec<usize> = cycle
                .iter()
                .filter_map(preferring)
                .filter(|&i| !given_up[i])
                .collect();
            if on_cycle.is_empty() {
                return None;
            }
            for i in on_cycle {
                given_up[i] = true;
            }
        }
        None
    }
}

/// The order in which tiers are met: strokes, preparations, retractions,
/// holds.
fn tier_rank(tier: Tier) -> usize {
    match tier {
        Tier::Stroke => 0,
        Tier::Preparation => 1,
        Tier::Retraction => 2,
        Tier::Hold => 3,
    }
}
