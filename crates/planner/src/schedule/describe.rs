//! Saying in words why a set of constraints cannot all hold.

use super::difference::Edge;
use super::timing::{BehaviourModel, Point};
use crate::bml::{Block, Relation};

/// Who asked for an edge of the system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Owner {
    /// Nothing before the block start.
    Bound,
    /// A behaviour's own chain of phases.
    Structure(usize),
    /// Sync attribute `k` of behaviour `b`.
    Attribute(usize, usize),
    /// A `<constraint>` child.
    Constraint(usize),
}

pub(super) fn point_name(model: &BehaviourModel, p: Point) -> String {
    match p {
        Point::Sync(s) => s.as_str().to_string(),
        Point::Text(i) => model.text_syncs.get(i).cloned().unwrap_or_default(),
        Point::Repeat(i) => format!("stroke:{}", i + 2),
    }
}

fn seconds(t: f64) -> String {
    format!("{t:.3} s")
}

/// The parts of a positive cycle, in order, and by how much they conflict.
/// `node_name` names a node of the system (`behaviour:point`).
pub(super) fn describe_cycle(
    block: &Block,
    node_name: &dyn Fn(usize) -> String,
    cycle: &[Edge],
    owners: &[Owner],
) -> String {
    let total: f64 = cycle.iter().map(|e| e.weight).sum();
    // Start the walk where one owner's run begins, so that no run is split.
    let n = cycle.len();
    let first = (0..n)
        .find(|&k| owners[k] != owners[(k + n - 1) % n])
        .unwrap_or(0);
    let cycle: Vec<Edge> = (0..n).map(|k| cycle[(first + k) % n]).collect();
    let owners: Vec<Owner> = (0..n).map(|k| owners[(first + k) % n]).collect();
    let mut parts: Vec<String> = Vec::new();
    let mut k = 0;
    while k < cycle.len() {
        let owner = owners[k];
        // Consecutive edges of the same owner read as one statement.
        let mut j = k;
        let mut weight = 0.0;
        while j < cycle.len() && owners[j] == owner {
            weight += cycle[j].weight;
            j += 1;
        }
        let (from, to) = (cycle[k].from as usize, cycle[j - 1].to as usize);
        let text = match owner {
            Owner::Bound => "nothing may start before the block".to_string(),
            Owner::Structure(b) => {
                let id = &block.behaviours[b].id;
                let (a, z) = (node_name(from), node_name(to));
                if weight >= 0.0 {
                    format!("{id} needs at least {} from {a} to {z}", seconds(weight))
                } else {
                    format!("{id} has {a} at most {} after {z}", seconds(-weight))
                }
            }
            Owner::Attribute(b, a) => {
                let attr = &block.behaviours[b].timing[a];
                format!(
                    "{}=\"{}\" ({})",
                    attr.sync.as_str(),
                    attr.reference.text.trim(),
                    attr.reference.pos
                )
            }
            Owner::Constraint(c) => {
                let constraint = &block.constraints[c];
                let name = match constraint.relation {
                    Relation::Synchronize => "synchronize",
                    Relation::Before => "before",
                    Relation::After => "after",
                };
                format!("<{name}> ({})", constraint.pos)
            }
        };
        if !parts.contains(&text) {
            parts.push(text);
        }
        k = j;
    }
    format!(
        "{} (together {} too tight)",
        parts.join("; "),
        seconds(total)
    )
}
