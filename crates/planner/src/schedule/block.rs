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
    /// For each node: its behaviour and point (node 0, the block start, has none).
    pub node_owner: Vec<Option<(usize, Point)>>,
    /// Behaviour index by id (ids are unique within a block).
    ids: HashMap<&'a str, usize>,
    /// For each behaviour: the index of each speech `<sync>` by id.
    text_ids: Vec<HashMap<String, usize>>,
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
            node_owner: vec![None],
            ids: block
                .behaviours
                .iter()
                .enumerate()
                .rev()
                .map(|(i, b)| (b.id.as_str(), i))
                .collect(),
            text_ids: Vec::with_capacity(count),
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
            plan.text_ids.push(
                model
                    .text_syncs
                    .iter()
                    .enumerate()
                    .rev()
                    .map(|(k, id)| (id.clone(), k))
                    .collect(),
            );
            plan.models.push(model);
        }
        for i in 0..count {
            let model = &plan.models[i];
            let next = |p: Point, owner: &mut Vec<Option<(usize, Point)>>| {
                owner.push(Some((i, p)));
                owner.len() - 1
            };
            let std = SyncName::ALL.map(|s| next(Point::Sync(s), &mut plan.node_owner));
            let text = (0..model.text_syncs.len())
                .map(|k| next(Point::Text(k), &mut plan.node_owner))
                .collect();
            let repeats = (0..model.repeats)
                .map(|k| next(Point::Repeat(k), &mut plan.node_owner))
                .collect();
            plan.nodes.push(Nodes { std, text, repeats });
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
        let Some((sys, earliest)) = self.solve() else {
            result.failed = self.failed;
            return result;
        };
        let provisional = self.prefer(&sys, earliest);
        let before = self.models.clone();
        self.choose_limbs(&provisional);
        // Unchanged durations (no arm gesture, or arms as assumed): the
        // provisional solution is the final one.
        let d = if self.models == before {
            provisional
        } else {
            let Some((sys, earliest)) = self.solve() else {
                result.failed = self.failed;
                return result;
            };
            self.prefer(&sys, earliest)
        };
        for (i, b) in self.block.behaviours.iter().enumerate() {
            if !self.live[i] {
                continue;
            }
            let nodes = &self.nodes[i];
            let model = &self.models[i];
            let sync = nodes.std.map(|n| self.time(&d, n));
            let text_syncs = model
                .text_syncs
                .iter()
                .zip(&nodes.text)
                .map(|(id, &n)| (id.clone(), self.time(&d, n)))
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
                speech: self.speech[i].clone(),
                speech_provider: self.speech_provider[i].clone(),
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
        match self.node_owner[node] {
            None => "the block start".to_string(),
            Some((b, p)) => format!(
                "{}:{}",
                self.block.behaviours[b].id,
                point_name(&self.models[b], p)
            ),
        }
    }
}
