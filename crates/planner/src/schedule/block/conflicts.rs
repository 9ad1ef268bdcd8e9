//! The block's system of difference constraints, and giving up the
//! cheapest part of each conflict until the rest is consistent.

use super::Plan;
use crate::bml::{BehaviourKind, Relation};
use crate::diagnostics::WarningType;
use crate::schedule::describe::{describe_cycle, Owner};
use crate::schedule::difference::{Solver, System};
use crate::schedule::timing::Stretch;

impl Plan<'_> {
    /// The constraint system of the live behaviours and constraints.
    pub(super) fn build(&self) -> (System, Vec<Owner>) {
        // Room for the constraints at once rather than by doubling,
        // copying and faulting in ever larger arrays (counted from the
        // models' lengths, which lie side by side; a bound for the start,
        // the few other points that need one may still grow the array).
        let behaviours = (0..self.block.behaviours.len()).filter(|&i| self.live[i]);
        let edges: usize = behaviours
            .map(|i| {
                let m = &self.models[i];
                1 + m.phases.len() + 2 * (m.fixed.len() + self.block.behaviours[i].timing.len())
            })
            .sum();
        let mut sys = System::with_capacity(self.node_count(), edges);
        let mut owners = Vec::with_capacity(2 * self.block.behaviours.len() + 1);
        owners.push(Owner::Bound);
        for (i, b) in self.block.behaviours.iter().enumerate() {
            if !self.live[i] {
                continue;
            }
            let nodes = &self.nodes[i];
            let model = &self.models[i];
            // Nothing before the block start; a point its own model keeps
            // after the behaviour's start is bound through that start (a
            // constraint fewer for each: a long block's system stays small).
            for (v, after) in nodes.all().zip(model.after_start()) {
                if !after || v == nodes.std[0] {
                    sys.at_least(0, v, 0.0, 0);
                }
            }
            owners.push(Owner::Structure(i));
            let tag = owners.len() - 1;
            // The preferred durations, for the optimistic start of the
            // fixing ([`Plan::prefer`]); a rigid behaviour has none.
            let rigid = model.stretch == Stretch::Rigid;
            for p in &model.phases {
                let d = p.durations;
                let preferred = if rigid { d.min } else { d.pref };
                sys.at_least_preferring(
                    nodes.node(p.from),
                    nodes.node(p.to),
                    d.min,
                    preferred,
                    tag,
                );
            }
            for (from, to, value) in &model.fixed {
                sys.equal(nodes.node(*from), nodes.node(*to), *value, tag);
            }
            for (k, attr) in b.timing.iter().enumerate() {
                if let Ok((target, offset)) = self.resolve_attribute(i, k) {
                    owners.push(Owner::Attribute(i, k));
                    let own = nodes.std[attr.sync.index()];
                    sys.equal(target, own, offset, owners.len() - 1);
                }
            }
        }
        for (c, constraint) in self.block.constraints.iter().enumerate() {
            if !self.constraint_live[c] {
                continue;
            }
            let anchor = constraint
                .anchor
                .as_ref()
                .and_then(|r| self.resolve(r).ok());
            let terms: Vec<(usize, f64)> = constraint
                .syncs
                .iter()
                .filter_map(|r| self.resolve(r).ok())
                .collect();
            owners.push(Owner::Constraint(c));
            let tag = owners.len() - 1;
            match constraint.relation {
                Relation::Synchronize => {
                    let all: Vec<(usize, f64)> = anchor.into_iter().chain(terms).collect();
                    if let Some(&(n0, o0)) = all.first() {
                        for &(n, o) in &all[1..] {
                            // x_n + o = x_n0 + o0
                            sys.equal(n0, n, o0 - o, tag);
                        }
                    }
                }
                Relation::Before | Relation::After => {
                    let Some((na, oa)) = anchor else { continue };
                    for (n, o) in terms {
                        if constraint.relation == Relation::Before {
                            // x_n + o <= x_a + oa
                            sys.at_least(n, na, o - oa, tag);
                        } else {
                            sys.at_least(na, n, oa - o, tag);
                        }
                    }
                }
            }
        }
        (sys, owners)
    }

    /// Solves, giving up one part of each conflict until the rest is
    /// consistent: the system, ready for the fixing, and a solution of it
    /// to start from (the earliest times with preferred durations where
    /// those are consistent, else the earliest times). `None` when the
    /// block cannot be performed at all.
    pub(super) fn solve(&mut self) -> Option<(Solver, Vec<f64>)> {
        loop {
            if self.failed {
                return None;
            }
            let (sys, owners) = self.build();
            let solver = Solver::new(sys);
            // A system with its preferences met is consistent without them:
            // the earliest times alone are needed only when it is not.
            if let Some(times) = self.optimistic_times(&solver, &owners) {
                return Some((solver, times));
            }
            let cycle = match solver.longest_from(0) {
                Ok(earliest) => return Some((solver, earliest)),
                // A conflict among the behaviours themselves says more than
                // one through "nothing before the block start".
                Err(cycle) if cycle.iter().any(|e| owners[e.tag as usize] == Owner::Bound) => {
                    solver
                        .system()
                        .positive_cycle(|e| owners[e.tag as usize] != Owner::Bound)
                        .unwrap_or(cycle)
                }
                Err(cycle) => cycle,
            };
            let parts: Vec<Owner> = cycle.iter().map(|e| owners[e.tag as usize]).collect();
            let conflict = describe_cycle(self.block, &|n| self.node_name(n), &cycle, &parts);
            // Behaviours whose own timing or structure is in the conflict.
            let mut candidates: Vec<(bool, bool, std::cmp::Reverse<usize>)> = Vec::new();
            for part in &parts {
                let i = match part {
                    Owner::Structure(i) | Owner::Attribute(i, _) => *i,
                    _ => continue,
                };
                if self.protected[i] {
                    continue;
                }
                let is_speech = matches!(self.block.behaviours[i].kind, BehaviourKind::Speech(_));
                let timed_here = parts
                    .iter()
                    .any(|p| matches!(p, Owner::Attribute(j, _) if *j == i));
                let key = (is_speech, !timed_here, std::cmp::Reverse(i));
                if !candidates.contains(&key) {
                    candidates.push(key);
                }
            }
            candidates.sort();
            if let Some(&(_, _, std::cmp::Reverse(i))) = candidates.first() {
                let b = &self.block.behaviours[i];
                let id = self.behaviour_warning_id(i);
                let pos = b.pos;
                let message = format!(
                    "\"{}\" cannot be scheduled: {conflict}; \"{}\" is left out",
                    b.id, b.id
                );
                self.warn(WarningType::ImpossibleToSchedule, id, pos, message);
                self.live[i] = false;
                self.check_references();
                continue;
            }
            let constraint = parts
                .iter()
                .filter_map(|p| match p {
                    Owner::Constraint(c) if !self.block.constraints[*c].required => Some(*c),
                    _ => None,
                })
                .max();
            if let Some(c) = constraint {
                let id = self.constraint_warning_id(c);
                let pos = self.block.constraints[c].pos;
                self.warn(
                    WarningType::ImpossibleToSchedule,
                    id,
                    pos,
                    format!("constraint cannot be met: {conflict}; it is ignored"),
                );
                self.constraint_live[c] = false;
                continue;
            }
            let pos = self.block.pos;
            self.fail_block(
                pos,
                format!("its required timing cannot be met: {conflict}"),
            );
            return None;
        }
    }
}
