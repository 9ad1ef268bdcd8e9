//! Scheduling one block: the plan's nodes and its run from references
//! through conflicts and preferred durations to limb choice.

use std::collections::HashMap;

use gestus_speech::{SpeechPiece, SpeechRequest, SpeechTiming};

use super::describe::point_name;
use super::earlier::Earlier;
use super::hands::Hands;
use super::timing::{BehaviourModel, Point};
use super::{ScheduledBehaviour, ScheduledBlock, SchedulerContext};
use crate::bml::{Behaviour, BehaviourKind, Block, RefTarget, SpeechSpec, SpeechText, SyncName};
use crate::diagnostics::{Warning, WarningType};

mod conflicts;
mod limbs;
mod models;
mod preferences;
mod references;

/// The system's nodes of one behaviour.
#[derive(Debug, Clone)]
pub(super) struct Nodes {
    pub std: [usize; 7],
    pub text: Vec<usize>,
    pub repeats: Vec<usize>,
}

impl Nodes {
    fn node(&self, p: Point) -> usize {
        match p {
            Point::Sync(s) => self.std[s.index()],
            Point::Text(i) => self.text[i],
            Point::Repeat(i) => self.repeats[i],
        }
    }

    fn all(&self) -> impl Iterator<Item = usize> + '_ {
        self.std
            .iter()
            .chain(&self.text)
            .chain(&self.repeats)
            .copied()
    }
}

pub(super) struct Plan<'a> {
    file: &'a str,
    pub block: &'a Block,
    start: f64,
    prior: &'a Earlier,
    ctx: &'a SchedulerContext<'a>,
    pub nodes: Vec<Nodes>,
    /// Nodes of the system: the block start (node 0), then each behaviour's
    /// points in turn (its seven sync points, speech `<sync>` points,
    /// repeated strokes), so that a node's owner is found by search.
    node_count: usize,
    /// Behaviour index by id (ids are unique within a block).
    ids: HashMap<&'a str, usize>,
    /// For each behaviour: the index of each speech `<sync>` by id.
    text_ids: Vec<HashMap<&'a str, usize>>,
    /// For each behaviour: what each of its sync attributes stands for.
    attribute_targets: Vec<Vec<references::Target>>,
    live: Vec<bool>,
    protected: Vec<bool>,
    constraint_live: Vec<bool>,
    pub models: Vec<BehaviourModel>,
    speech: Vec<Option<SpeechTiming>>,
    speech_provider: Vec<Option<String>>,
    performed: Vec<bool>,
    hands: Vec<Option<Hands>>,
    coart_into: Vec<Option<usize>>,
    coart_from: Vec<Option<usize>>,
    warnings: Vec<Warning>,
    failed: bool,
}

fn is_arm(b: &Behaviour) -> bool {
    matches!(
        b.kind,
        BehaviourKind::Gesture(_) | BehaviourKind::Pointing(_)
    )
}

fn speech_request(spec: &SpeechSpec) -> SpeechRequest {
    let pieces = spec
        .text
        .iter()
        .map(|p| match p {
            SpeechText::Words(w) => SpeechPiece::Text(w.clone()),
            SpeechText::Sync { id, .. } => SpeechPiece::Sync(id.clone()),
        })
        .collect();
    SpeechRequest { pieces }
}

pub(super) fn schedule_block(
    file: &str,
    block: &Block,
    start: f64,
    prior: &Earlier,
    ctx: &SchedulerContext,
    warnings: &mut Vec<Warning>,
) -> ScheduledBlock {
    let mut plan = Plan::new(file, block, start, prior, ctx);
    plan.check_references();
    plan.check_constraint_references();
    let result = plan.run();
    warnings.append(&mut plan.warnings);
    result
}

impl<'a> Plan<'a> {
    fn new(
        file: &'a str,
        block: &'a Block,
        start: f64,
        prior: &'a Earlier,
        ctx: &'a SchedulerContext<'a>,
    ) -> Self {
        let count = block.behaviours.len();
        let mut plan = Plan {
            file,
            block,
            start,
            prior,
            ctx,
            nodes: Vec::with_capacity(count),
            node_count: 1,
            ids: block
                .behaviours
                .iter()
                .enumerate()
                .rev()
                .map(|(i, b)| (b.id.as_str(), i))
                .collect(),
            text_ids: Vec::with_capacity(count),
            attribute_targets: Vec::with_capacity(count),
            live: vec![true; count],
            protected: block.behaviours.iter().map(|b| b.required).collect(),
            constraint_live: vec![true; block.constraints.len()],
            models: Vec::with_capacity(count),
            speech: vec![None; count],
            speech_provider: vec![None; count],
            performed: vec![true; count],
            hands: vec![None; count],
            coart_into: vec![None; count],
            coart_from: vec![None; count],
            warnings: Vec::new(),
            failed: false,
        };
        for (i, b) in block.behaviours.iter().enumerate() {
            let model = plan.initial_model(i, b);
            // The model's speech sync points are the text's, in order (none
            // when the speech could not be timed).
            let mut text_ids = HashMap::new();
            if let BehaviourKind::Speech(spec) = &b.kind {
                if !model.text_syncs.is_empty() {
                    for (k, id) in spec.sync_ids().enumerate() {
                        text_ids.entry(id).or_insert(k);
                    }
                }
            }
            plan.text_ids.push(text_ids);
            plan.models.push(model);
        }
        for model in &plan.models {
            let first = plan.node_count;
            let std = std::array::from_fn(|k| first + k);
            let text_end = first + 7 + model.text_syncs.len();
            let text = (first + 7..text_end).collect();
            let repeats = (text_end..text_end + model.repeats).collect();
            plan.node_count = text_end + model.repeats;
            plan.nodes.push(Nodes { std, text, repeats });
        }
        // References are resolved once: only whether their behaviour is
        // still live changes while the block is solved.
        for b in &block.behaviours {
            let targets = b.timing.iter().map(|t| plan.target(&t.reference)).collect();
            plan.attribute_targets.push(targets);
        }
        // A behaviour a required constraint refers to may not be given up either.
        for c in block.constraints.iter().filter(|c| c.required) {
            for r in c.anchor.iter().chain(&c.syncs) {
                if let RefTarget::Point {
                    block: None,
                    behaviour,
                    ..
                } = &r.target
                {
                    if let Some(&i) = plan.ids.get(behaviour.as_str()) {
                        plan.protected[i] = true;
                    }
                }
            }
        }
        plan
    }

    fn warn(&mut self, kind: WarningType, id: String, pos: crate::SourcePos, message: String) {
        self.warnings.push(Warning {
            kind,
            id,
            file: self.file.to_string(),
            pos: Some(pos),
            message,
        });
    }

    fn behaviour_warning_id(&self, b: usize) -> String {
        format!("{}:{}", self.block.id, self.block.behaviours[b].id)
    }

    fn constraint_warning_id(&self, c: usize) -> String {
        match &self.block.constraints[c].id {
            Some(id) => format!("{}:{}", self.block.id, id),
            None => self.block.id.clone(),
        }
    }

    fn fail_block(&mut self, pos: crate::SourcePos, why: String) {
        self.failed = true;
        self.live.iter_mut().for_each(|l| *l = false);
        let id = self.block.id.clone();
        self.warn(
            WarningType::ImpossibleToSchedule,
            id,
            pos,
            format!("{why}; block \"{}\" is not performed", self.block.id),
        );
    }

    /// Absolute time of a node from times relative to the block start.
    fn time(&self, d: &[f64], node: usize) -> f64 {
        self.start + d[node].max(0.0)
    }

    fn run(&mut self) -> ScheduledBlock {
        let mut result = ScheduledBlock {
            id: self.block.id.clone(),
            composition: self.block.composition,
            start: self.start,
            end: self.start,
            behaviours: Vec::new(),
            failed: false,
            replaced: false,
        };
        let Some((solver, potential)) = self.solve() else {
            result.failed = self.failed;
            return result;
        };
        let provisional = self.prefer(solver, potential);
        // Unchanged durations (no arm gesture, or arms as assumed): the
        // provisional solution is the final one.
        let d = if !self.choose_limbs(&provisional) {
            provisional
        } else {
            let Some((solver, potential)) = self.solve() else {
                result.failed = self.failed;
                return result;
            };
            self.prefer(solver, potential)
        };
        result
            .behaviours
            .reserve(self.live.iter().filter(|&&l| l).count());
        for (i, b) in self.block.behaviours.iter().enumerate() {
            if !self.live[i] {
                continue;
            }
            let nodes = &self.nodes[i];
            let sync = nodes.std.map(|n| self.time(&d, n));
            // The plan is done with: what it holds moves into the result.
            let text_syncs = std::mem::take(&mut self.models[i].text_syncs)
                .into_iter()
                .zip(&nodes.text)
                .map(|(id, &n)| (id, self.time(&d, n)))
                .collect();
            let stroke_repeats = nodes.repeats.iter().map(|&n| self.time(&d, n)).collect();
            let name = |k: Option<usize>| k.map(|k| self.block.behaviours[k].id.clone());
            result.behaviours.push(ScheduledBehaviour {
                id: b.id.clone(),
                element: b.element.clone(),
                index: i,
                sync,
                text_syncs,
                stroke_repeats,
                hands: if is_arm(b) { self.hands[i] } else { None },
                coarticulates_into: name(self.coart_into[i]),
                coarticulated_from: name(self.coart_from[i]),
                speech: self.speech[i].take(),
                speech_provider: self.speech_provider[i].take(),
                performed: self.performed[i],
            });
        }
        result.end = result
            .behaviours
            .iter()
            .filter(|b| b.performed)
            .map(|b| b.sync[6])
            .fold(self.start, f64::max);
        result
    }

    /// `behaviour:point` for messages.
    pub(super) fn node_name(&self, node: usize) -> String {
        if node == 0 {
            return "the block start".to_string();
        }
        // The last behaviour whose first node is at or before this one.
        let b = self.nodes.partition_point(|n| n.std[0] <= node) - 1;
        let nodes = &self.nodes[b];
        let k = node - nodes.std[0];
        let p = if k < 7 {
            Point::Sync(SyncName::ALL[k])
        } else if k < 7 + nodes.text.len() {
            Point::Text(k - 7)
        } else {
            Point::Repeat(k - 7 - nodes.text.len())
        };
        format!(
            "{}:{}",
            self.block.behaviours[b].id,
            point_name(&self.models[b], p)
        )
    }

    /// Nodes of the system.
    pub(super) fn node_count(&self) -> usize {
        self.node_count
    }
}
