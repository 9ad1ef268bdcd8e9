//! What sync references stand for, and leaving out what refers to nothing.

use super::Plan;
use crate::bml::{RefTarget, SyncName, SyncRef};
use crate::diagnostics::WarningType;

#[derive(Clone)]
pub(super) enum RefProblem {
    UnknownBlock(String),
    UnknownBehaviour(String),
    UnknownSync(String, String),
    Dropped(String),
}

impl RefProblem {
    pub(super) fn explain(&self, block: &str) -> String {
        match self {
            RefProblem::UnknownBlock(b) => format!("no block \"{b}\" came before this one"),
            RefProblem::UnknownBehaviour(b) => {
                format!("block \"{block}\" has no behaviour \"{b}\"")
            }
            RefProblem::UnknownSync(b, s) => format!("behaviour \"{b}\" has no sync point \"{s}\""),
            RefProblem::Dropped(b) => format!("\"{b}\" was left out"),
        }
    }
}

/// What a reference stands for: the node and offset (or why there is
/// none), and the behaviour of the block it names, whose being left out
/// makes it stand for nothing.
#[derive(Clone)]
pub(super) struct Target {
    behaviour: Option<usize>,
    node: Result<(usize, f64), RefProblem>,
}

impl Plan<'_> {
    pub(super) fn sync_node(&self, b: usize, sync: &str, iteration: Option<u32>) -> Option<usize> {
        let nodes = &self.nodes[b];
        if let Some(k) = iteration {
            return match k {
                1 => Some(nodes.std[SyncName::Stroke.index()]),
                k => nodes.repeats.get(k as usize - 2).copied(),
            };
        }
        if let Some(s) = SyncName::parse(sync) {
            return Some(nodes.std[s.index()]);
        }
        self.text_ids[b].get(sync).map(|&k| nodes.text[k])
    }

    /// The node and offset a reference stands for.
    pub(super) fn resolve(&self, r: &SyncRef) -> Result<(usize, f64), RefProblem> {
        self.live_target(self.target(r))
    }

    /// The node and offset sync attribute `k` of behaviour `i` stands for
    /// (found once, when the plan was made).
    pub(super) fn resolve_attribute(&self, i: usize, k: usize) -> Result<(usize, f64), RefProblem> {
        self.live_target(self.attribute_targets[i][k].clone())
    }

    /// A target, unless the behaviour it lies on was left out.
    fn live_target(&self, target: Target) -> Result<(usize, f64), RefProblem> {
        match target.behaviour {
            Some(b) if !self.live[b] => {
                Err(RefProblem::Dropped(self.block.behaviours[b].id.clone()))
            }
            _ => target.node,
        }
    }

    /// What a reference stands for, whether or not its behaviour is left out.
    pub(super) fn target(&self, r: &SyncRef) -> Target {
        let behaviour = match &r.target {
            RefTarget::Point {
                block, behaviour, ..
            } if block.as_deref().is_none_or(|b| b == self.block.id) => {
                self.ids.get(behaviour.as_str()).copied()
            }
            _ => None,
        };
        Target {
            behaviour,
            node: self.node_of(r),
        }
    }

    /// The node and offset a reference stands for, whether or not its
    /// behaviour is left out.
    fn node_of(&self, r: &SyncRef) -> Result<(usize, f64), RefProblem> {
        let (block, behaviour, sync, iteration, unsplit) = match &r.target {
            RefTarget::BlockStart => return Ok((0, r.offset)),
            RefTarget::Point {
                block,
                behaviour,
                sync,
                iteration,
                unsplit,
            } => (block, behaviour, sync, *iteration, unsplit),
        };
        if let Some(other) = block.as_deref().filter(|b| *b != self.block.id) {
            let Some(earlier) = self.prior.behaviour(other, behaviour) else {
                if !self.prior.has_block(other) {
                    return Err(RefProblem::UnknownBlock(other.to_string()));
                }
                return Err(RefProblem::UnknownBehaviour(format!("{other}:{behaviour}")));
            };
            let time = earlier
                .time(sync, iteration)
                .or_else(|| {
                    unsplit
                        .as_deref()
                        .and_then(|u| earlier.time(u, None))
                        .map(|t| t - r.offset)
                })
                .ok_or_else(|| {
                    RefProblem::UnknownSync(format!("{other}:{behaviour}"), sync.clone())
                })?;
            return Ok((0, time - self.start + r.offset));
        }
        let Some(&i) = self.ids.get(behaviour.as_str()) else {
            return Err(RefProblem::UnknownBehaviour(behaviour.clone()));
        };
        if let Some(node) = self.sync_node(i, sync, iteration) {
            return Ok((node, r.offset));
        }
        // "s-1" may be a sync id rather than "s" minus one second.
        if let Some(node) = unsplit.as_deref().and_then(|u| self.sync_node(i, u, None)) {
            return Ok((node, 0.0));
        }
        let name = match iteration {
            Some(k) => format!("{sync}:{k}"),
            None => sync.clone(),
        };
        Err(RefProblem::UnknownSync(behaviour.clone(), name))
    }

    /// Leaves out behaviours whose own timing refers to something that is not
    /// there (until nothing changes: leaving one out may orphan another).
    pub(super) fn check_references(&mut self) {
        loop {
            let mut changed = false;
            for i in 0..self.block.behaviours.len() {
                if !self.live[i] {
                    continue;
                }
                let b = &self.block.behaviours[i];
                let problem =
                    b.timing.iter().enumerate().find_map(|(k, attr)| {
                        self.resolve_attribute(i, k).err().map(|p| (attr, p))
                    });
                if let Some((attr, problem)) = problem {
                    let why = format!(
                        "{}=\"{}\": {}",
                        attr.sync.as_str(),
                        attr.reference.text.trim(),
                        problem.explain(&self.block.id)
                    );
                    if self.protected[i] {
                        self.fail_block(
                            attr.reference.pos,
                            format!("required behaviour \"{}\": {why}", b.id),
                        );
                        return;
                    }
                    let id = self.behaviour_warning_id(i);
                    self.warn(
                        WarningType::ImpossibleToSchedule,
                        id,
                        attr.reference.pos,
                        format!("{why}; \"{}\" is left out", b.id),
                    );
                    self.live[i] = false;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }

    /// Warns once about constraint references that cannot be resolved; a
    /// required constraint with one makes the block fail.
    pub(super) fn check_constraint_references(&mut self) {
        if self.failed {
            return;
        }
        for c in 0..self.block.constraints.len() {
            let constraint = &self.block.constraints[c];
            for r in constraint.anchor.iter().chain(&constraint.syncs) {
                match self.resolve(r) {
                    Ok(_) | Err(RefProblem::Dropped(_)) => {}
                    Err(problem) => {
                        let why = format!(
                            "ref=\"{}\": {}",
                            r.text.trim(),
                            problem.explain(&self.block.id)
                        );
                        if constraint.required {
                            self.fail_block(r.pos, format!("required constraint: {why}"));
                            return;
                        }
                        let id = self.constraint_warning_id(c);
                        self.warn(
                            WarningType::ImpossibleToSchedule,
                            id,
                            r.pos,
                            format!("{why}; this reference is ignored"),
                        );
                    }
                }
            }
        }
    }
}
