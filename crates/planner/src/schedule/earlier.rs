//! What a block sees of the blocks scheduled before it: which of them are
//! still live, their behaviours and sync points by name, when the last one
//! ends, and what each arm was doing. Kept up to date as each block is
//! added, so that scheduling a block costs in proportion to that block and
//! not to everything before it (a document of a thousand blocks referring
//! back would otherwise scan all earlier behaviours for each).

use std::collections::{BTreeMap, HashMap};

use super::hands::Arm;
use super::{ScheduledBehaviour, ScheduledBlock};
use crate::bml::{Block, RefTarget, SyncName};

/// The blocks so far, and indices of the live ones (those after the last
/// REPLACE). A block's behaviours are indexed, and its arm gestures added
/// to the history, only when a later block comes that may need them: a
/// document of one block pays nothing for them.
#[derive(Default)]
pub(super) struct Earlier {
    blocks: Vec<ScheduledBlock>,
    /// Blocks before this one were replaced.
    first_live: usize,
    /// Latest end of a live block (0 when there is none).
    end: f64,
    /// Live block by id (the first of an id).
    ids: HashMap<String, usize>,
    /// For each block, once a later block refers to it: its behaviours by
    /// id (the first of an id), and the speech `<sync>` times of each
    /// speech by sync id.
    indexed: Vec<Option<Index>>,
    /// The live blocks' arm gestures ...
    arms: ArmHistory,
    /// ... of the blocks before this one.
    arms_until: usize,
}

struct Index {
    behaviours: HashMap<String, usize>,
    syncs: HashMap<usize, HashMap<String, f64>>,
}

impl Index {
    fn new(block: &ScheduledBlock) -> Self {
        let mut behaviours = HashMap::with_capacity(block.behaviours.len());
        let mut syncs = HashMap::new();
        for (i, b) in block.behaviours.iter().enumerate() {
            behaviours.entry(b.id.clone()).or_insert(i);
            if !b.text_syncs.is_empty() {
                let mut by_id = HashMap::with_capacity(b.text_syncs.len());
                for (id, t) in &b.text_syncs {
                    by_id.entry(id.clone()).or_insert(*t);
                }
                syncs.insert(i, by_id);
            }
        }
        Index { behaviours, syncs }
    }
}

impl Earlier {
    /// Latest end of a live block: where an APPEND block starts.
    pub fn end(&self) -> f64 {
        self.end
    }

    /// Marks every block so far as replaced.
    pub fn replace_all(&mut self) {
        for b in &mut self.blocks[self.first_live..] {
            b.replaced = true;
        }
        self.first_live = self.blocks.len();
        self.end = 0.0;
        self.ids.clear();
        self.arms = ArmHistory::default();
        self.arms_until = self.blocks.len();
    }

    pub fn push(&mut self, block: ScheduledBlock) {
        let k = self.blocks.len();
        self.ids.entry(block.id.clone()).or_insert(k);
        self.end = self.end.max(block.end);
        self.indexed.push(None);
        self.blocks.push(block);
    }

    /// Makes ready what `block` may ask of the blocks before it: the arm
    /// gestures of every live block, and the index of each block it refers
    /// to.
    pub fn prepare_for(&mut self, block: &Block) {
        for scheduled in &self.blocks[self.arms_until..] {
            for b in &scheduled.behaviours {
                if let Some(hands) = b.hands {
                    for &arm in hands.arms() {
                        self.arms.insert(arm, b.sync[0], b.sync[4], b.sync[6]);
                    }
                }
            }
        }
        self.arms_until = self.blocks.len();
        let references = block
            .behaviours
            .iter()
            .flat_map(|b| b.timing.iter().map(|t| &t.reference))
            .chain(
                block
                    .constraints
                    .iter()
                    .flat_map(|c| c.anchor.iter().chain(&c.syncs)),
            );
        for r in references {
            if let RefTarget::Point {
                block: Some(other), ..
            } = &r.target
            {
                if let Some(&k) = self.ids.get(other.as_str()) {
                    if self.indexed[k].is_none() {
                        self.indexed[k] = Some(Index::new(&self.blocks[k]));
                    }
                }
            }
        }
    }

    pub fn into_blocks(self) -> Vec<ScheduledBlock> {
        self.blocks
    }

    /// A live block's behaviour by the block's and its own id (the block
    /// indexed by [`Self::prepare_for`]).
    pub fn behaviour(&self, block: &str, id: &str) -> Option<Found<'_>> {
        let &k = self.ids.get(block)?;
        let index = self.indexed[k].as_ref()?;
        let &i = index.behaviours.get(id)?;
        Some(Found {
            behaviour: &self.blocks[k].behaviours[i],
            syncs: index.syncs.get(&i),
        })
    }

    /// Is there a live block of this id?
    pub fn has_block(&self, block: &str) -> bool {
        self.ids.contains_key(block)
    }

    /// The latest (stroke end, end) on `arm` of live gestures starting
    /// before `time`.
    pub fn arm_latest_before(&self, arm: Arm, time: f64) -> (f64, f64) {
        self.arms.latest_before(arm, time)
    }
}

/// A behaviour of an earlier block.
pub(super) struct Found<'a> {
    behaviour: &'a ScheduledBehaviour,
    syncs: Option<&'a HashMap<String, f64>>,
}

impl Found<'_> {
    /// The time of one of its sync points: a standard one, a speech
    /// `<sync>`, or the stroke of repetition `iteration`.
    pub fn time(&self, sync: &str, iteration: Option<u32>) -> Option<f64> {
        let b = self.behaviour;
        if let Some(k) = iteration {
            return match k {
                1 => Some(b.time(SyncName::Stroke)),
                k => b.stroke_repeats.get(k as usize - 2).copied(),
            };
        }
        if let Some(s) = SyncName::parse(sync) {
            return Some(b.time(s));
        }
        self.syncs?.get(sync).copied()
    }
}

/// The arm gestures of earlier blocks, for each arm the latest stroke end
/// and end of those starting before a time. Unlike a block's own gestures,
/// whose start times are all known before any is assigned (a Fenwick tree
/// over them, [`super::hands`]), these arrive block by block at any time
/// (MERGE blocks all start at 0), so each is a staircase of prefix maxima.
#[derive(Default)]
struct ArmHistory {
    /// Per arm: (stroke end, end) staircases.
    arms: [(Staircase, Staircase); 2],
}

impl ArmHistory {
    fn insert(&mut self, arm: Arm, start: f64, stroke_end: f64, end: f64) {
        let (strokes, ends) = &mut self.arms[arm.index()];
        // A stroke ends by the gesture's end; the end is what overlaps.
        strokes.insert(start, stroke_end.min(end));
        ends.insert(start, end);
    }

    fn latest_before(&self, arm: Arm, time: f64) -> (f64, f64) {
        let (strokes, ends) = &self.arms[arm.index()];
        (strokes.max_before(time), ends.max_before(time))
    }
}

/// The largest value among entries whose key lies before a time, under
/// insertions in any order. Only entries no earlier one dominates are kept
/// (keys and values both increase along the map), so an insertion and a
/// query each cost a logarithmic search, plus the entries an insertion
/// makes redundant, each removed once.
#[derive(Default)]
struct Staircase {
    steps: BTreeMap<Key, f64>,
}

/// An f64 in its total order (keys are finite times).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key(f64);

impl Eq for Key {}

impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Key {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

impl Staircase {
    fn insert(&mut self, key: f64, value: f64) {
        // An entry at or before `key` with a value as large covers this one.
        if let Some((_, &v)) = self.steps.range(..=Key(key)).next_back() {
            if v >= value {
                return;
            }
        }
        self.steps.insert(Key(key), value);
        // Later entries no larger are now covered by this one.
        let covered: Vec<Key> = self
            .steps
            .range(Key(key)..)
            .skip(1)
            .take_while(|(_, &v)| v <= value)
            .map(|(&k, _)| k)
            .collect();
        for k in covered {
            self.steps.remove(&k);
        }
    }

    /// The largest value of entries with a key less than `time`
    /// (`-inf` when there is none).
    fn max_before(&self, time: f64) -> f64 {
        self.steps
            .range(..Key(time))
            .next_back()
            .map_or(f64::NEG_INFINITY, |(_, &v)| v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The staircase answers as the maximum over every entry before
        /// the time, whatever order the entries came in.
        #[test]
        fn staircase_is_the_prefix_maximum(
            entries in prop::collection::vec((0u8..40, -50i32..50), 0..60),
            queries in prop::collection::vec(0u8..42, 1..20),
        ) {
            let mut s = Staircase::default();
            for &(k, v) in &entries {
                s.insert(f64::from(k), f64::from(v));
            }
            for &q in &queries {
                let t = f64::from(q);
                let expected = entries
                    .iter()
                    .filter(|(k, _)| f64::from(*k) < t)
                    .map(|&(_, v)| f64::from(v))
                    .fold(f64::NEG_INFINITY, f64::max);
                prop_assert_eq!(s.max_before(t), expected);
            }
        }
    }
}
