//! The predicted sync times of every behaviour that runs: what the
//! `<predictionFeedback>` of the feedback document says, as values.

use gestus_planner::bml::SyncName;
use gestus_planner::feedback::predicted_sync;
use gestus_planner::schedule::Realization as Schedule;

/// One behaviour's seven sync times, seconds from the utterance's start.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictedBehaviour {
    /// `block:behaviour`, as in the feedback.
    pub id: String,
    /// The BML element (`gesture`, `speech`, `head`, ...).
    pub element: String,
    /// In [`SyncName::ALL`] order: start, ready, strokeStart, stroke,
    /// strokeEnd, relax, end.
    pub sync: [f64; 7],
}

impl PredictedBehaviour {
    /// The time of one sync point.
    pub fn time(&self, sync: SyncName) -> f64 {
        self.sync[sync.index()]
    }
}

/// Every performed behaviour of every block that has a prediction (not
/// failed, not replaced), in feedback order.
pub fn predicted_behaviours(schedule: &Schedule) -> Vec<PredictedBehaviour> {
    schedule
        .blocks
        .iter()
        .filter(|block| !block.failed && !block.replaced)
        .flat_map(|block| {
            block
                .behaviours
                .iter()
                .filter(|b| b.performed)
                .map(move |b| PredictedBehaviour {
                    id: format!("{}:{}", block.id, b.id),
                    element: b.element.clone(),
                    sync: predicted_sync(block, b),
                })
        })
        .collect()
}
