//! Choosing arms from provisional times, and co-articulation.

use super::{is_arm, Plan};
use crate::schedule::hands::{choose_arms, coarticulations, ArmRequest, ArmUse};

impl Plan<'_> {
    /// Chooses arms from the provisional times and finds co-articulations;
    /// rebuilds the arm models accordingly. Whether any model changed (if
    /// not, the provisional times are final).
    pub(super) fn choose_limbs(&mut self, d: &[f64]) -> bool {
        let arms: Vec<usize> = (0..self.block.behaviours.len())
            .filter(|&i| self.live[i] && self.performed[i] && is_arm(&self.block.behaviours[i]))
            .collect();
        let requests: Vec<ArmRequest> = arms
            .iter()
            .map(|&i| ArmRequest {
                key: i,
                options: self.ctx.gestures.hand_options(&self.block.behaviours[i]),
                start: self.time(d, self.nodes[i].std[0]),
                stroke_end: self.time(d, self.nodes[i].std[4]),
                end: self.time(d, self.nodes[i].std[6]),
            })
            .collect();
        let chosen = choose_arms(&requests, self.ctx.dominant, |arm, t| {
            self.prior.arm_latest_before(arm, t)
        });
        let mut changed = false;
        // Models were made for the arms assumed at first, preparing from
        // rest: only an arm that changed needs a new one.
        for (i, hands) in chosen {
            if self.hands[i] != Some(hands) {
                self.hands[i] = Some(hands);
                let model = self.arm_model(i, hands);
                changed |= model != self.models[i];
                self.models[i] = model;
            }
        }
        let uses: Vec<ArmUse> = arms
            .iter()
            .filter_map(|&i| {
                let hands = self.hands[i]?;
                let n = &self.nodes[i];
                let retraction = self.models[i]
                    .phases
                    .last()
                    .map_or(0.0, |p| p.durations.pref);
                Some(ArmUse {
                    key: i,
                    hands,
                    start: self.time(d, n.std[0]),
                    stroke_end: self.time(d, n.std[4]),
                    relax: self.time(d, n.std[5]),
                    end: self.time(d, n.std[6]),
                    retraction,
                })
            })
            .collect();
        let pairs = coarticulations(&uses);
        for &(a, b) in &pairs {
            self.coart_into[a] = Some(b);
            self.coart_from[b] = Some(a);
        }
        for i in pairs.into_iter().flat_map(|(a, b)| [a, b]) {
            if let Some(h) = self.hands[i] {
                let model = self.arm_model(i, h);
                changed |= model != self.models[i];
                self.models[i] = model;
            }
        }
        changed
    }
}
