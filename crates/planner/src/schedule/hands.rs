//! Which arm performs a gesture (the paper's §3.2: the free hand; the target's
//! side; handedness), and when a gesture flows straight into the next one on
//! the same arm instead of returning to rest (co-articulation).

use nalgebra::Vector3;

/// One arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Arm {
    Left,
    Right,
}

impl Arm {
    pub const BOTH: [Arm; 2] = [Arm::Left, Arm::Right];

    pub fn other(self) -> Arm {
        match self {
            Arm::Left => Arm::Right,
            Arm::Right => Arm::Left,
        }
    }

    pub fn index(self) -> usize {
        match self {
            Arm::Left => 0,
            Arm::Right => 1,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Arm::Left => "left",
            Arm::Right => "right",
        }
    }
}

/// The arms a gesture uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Hands {
    One(Arm),
    Both,
}

impl Hands {
    pub fn uses(self, arm: Arm) -> bool {
        match self {
            Hands::One(a) => a == arm,
            Hands::Both => true,
        }
    }

    pub fn arms(self) -> &'static [Arm] {
        match self {
            Hands::One(Arm::Left) => &[Arm::Left],
            Hands::One(Arm::Right) => &[Arm::Right],
            Hands::Both => &Arm::BOTH,
        }
    }

    /// BML `mode` spelling.
    pub fn as_mode(self) -> &'static str {
        match self {
            Hands::One(Arm::Left) => "LEFT_HAND",
            Hands::One(Arm::Right) => "RIGHT_HAND",
            Hands::Both => "BOTH_HANDS",
        }
    }
}

/// What the behaviour (its mode, its template) allows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HandOptions {
    /// Exactly these arms.
    Fixed(Hands),
    /// One arm, whichever is free; `prefer` (e.g. the side of a pointing
    /// target) breaks the tie when both are.
    Either { prefer: Option<Arm> },
}

/// Wrist positions in the body frame, one per arm (indexed by [`Arm::index`]).
pub type PerArm = [Vector3<f64>; 2];

/// One arm gesture placed in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmUse {
    /// Index of the behaviour in its block (or any caller key).
    pub key: usize,
    pub hands: Hands,
    pub start: f64,
    pub stroke_end: f64,
    pub relax: f64,
    pub end: f64,
    /// The retraction's preferred duration: how long the arm needs to get
    /// back to rest from this gesture.
    pub retraction: f64,
}

/// A request for limb choice: a gesture, what it allows, and when it runs
/// (provisionally).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmRequest {
    pub key: usize,
    pub options: HandOptions,
    pub start: f64,
    pub stroke_end: f64,
    pub end: f64,
}

/// How an arm stands towards a new gesture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Availability {
    /// Nothing assigned to it overlaps the gesture.
    Free,
    /// Only the retraction of an earlier gesture overlaps: the new one can
    /// follow on directly (a gesture unit, Kendon 1980).
    Flowing,
    /// An earlier gesture's stroke is still running when the new one starts.
    Busy,
}

/// Assigns arms. Gestures whose arms are given (mode, template) hold them
/// first; the others, in order of start time (then of `key`), get: an arm
/// that is free or whose last gesture is past its stroke — preferring the
/// requested side (a pointing target's), then the arm that continues a
/// gesture unit, then the dominant one; if both are mid-stroke, the arm that
/// becomes free first (the new gesture takes it over). `earlier(arm, t)` is
/// the latest (stroke end, end) on `arm` of earlier blocks' gestures that
/// start before `t`.
pub fn choose_arms(
    requests: &[ArmRequest],
    dominant: Arm,
    earlier: impl Fn(Arm, f64) -> (f64, f64),
) -> Vec<(usize, Hands)> {
    let mut taken = Taken::new(requests.iter().map(|r| r.start));
    let mut out = Vec::with_capacity(requests.len());
    for r in requests {
        if let HandOptions::Fixed(h) = r.options {
            taken.insert(h, r.start, r.stroke_end, r.end);
            out.push((r.key, h));
        }
    }
    let mut free: Vec<&ArmRequest> = requests
        .iter()
        .filter(|r| matches!(r.options, HandOptions::Either { .. }))
        .collect();
    free.sort_by(|a, b| a.start.total_cmp(&b.start).then(a.key.cmp(&b.key)));
    for r in free {
        let HandOptions::Either { prefer } = r.options else {
            continue;
        };
        // Of everything on the arm that starts before this gesture ends: the
        // latest stroke end and the latest end. It overlaps the gesture if it
        // ends after the gesture starts, and is mid-stroke if its stroke does.
        let latest = |arm: Arm| {
            let (stroke_end, end) = taken.latest_before(arm, r.end);
            let (before_stroke_end, before_end) = earlier(arm, r.end);
            (stroke_end.max(before_stroke_end), end.max(before_end))
        };
        let availability = |arm: Arm| {
            let (stroke_end, end) = latest(arm);
            if stroke_end > r.start + 1e-9 {
                Availability::Busy
            } else if end > r.start {
                Availability::Flowing
            } else {
                Availability::Free
            }
        };
        let busy_until = |arm: Arm| latest(arm).1;
        let usable: Vec<Arm> = [dominant, dominant.other()]
            .into_iter()
            .filter(|a| availability(*a) != Availability::Busy)
            .collect();
        let arm = match usable.as_slice() {
            [] => {
                let (a, b) = (dominant, dominant.other());
                if busy_until(b) < busy_until(a) {
                    b
                } else {
                    a
                }
            }
            [only] => *only,
            _ => match prefer {
                Some(p) => p,
                None => usable
                    .iter()
                    .copied()
                    .find(|a| availability(*a) == Availability::Flowing)
                    .unwrap_or(dominant),
            },
        };
        let hands = Hands::One(arm);
        taken.insert(hands, r.start, r.stroke_end, r.end);
        out.push((r.key, hands));
    }
    out.sort_by_key(|(k, _)| *k);
    out
}

/// The gestures assigned to each arm so far, as prefix maxima over their
/// start times (a Fenwick tree per arm, Fenwick 1994): the latest stroke end
/// and end of those starting before a given time, in logarithmic time, so
/// that limb choice stays near-linear in the number of gestures.
struct Taken {
    starts: Vec<f64>,
    /// (stroke end, end) maxima per arm.
    trees: [Vec<(f64, f64)>; 2],
}

impl Taken {
    fn new(starts: impl Iterator<Item = f64>) -> Self {
        let mut starts: Vec<f64> = starts.collect();
        starts.sort_by(f64::total_cmp);
        starts.dedup();
        let empty = vec![(f64::NEG_INFINITY, f64::NEG_INFINITY); starts.len() + 1];
        Self {
            starts,
            trees: [empty.clone(), empty],
        }
    }

    fn insert(&mut self, hands: Hands, start: f64, stroke_end: f64, end: f64) {
        // A stroke ends by the gesture's end; the end is what overlaps.
        let value = (stroke_end.min(end), end);
        let rank = self.starts.partition_point(|s| *s < start);
        for &arm in hands.arms() {
            let tree = &mut self.trees[arm.index()];
            let mut i = rank + 1;
            while i < tree.len() {
                tree[i].0 = tree[i].0.max(value.0);
                tree[i].1 = tree[i].1.max(value.1);
                i += i & i.wrapping_neg();
            }
        }
    }

    /// The latest (stroke end, end) on `arm` of gestures starting before `time`.
    fn latest_before(&self, arm: Arm, time: f64) -> (f64, f64) {
        let tree = &self.trees[arm.index()];
        let mut i = self.starts.partition_point(|s| *s < time);
        let mut best = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        while i > 0 {
            best.0 = best.0.max(tree[i].0);
            best.1 = best.1.max(tree[i].1);
            i -= i & i.wrapping_neg();
        }
        best
    }
}

/// Pairs (earlier, later) of gestures on the same arms where the later one
/// begins after the earlier one's stroke but before its arm would be back at
/// rest: the earlier one skips its retraction and the arm moves directly
/// into the later one's preparation (Kendon's gesture units; Kita et al.
/// 1998). Each gesture flows into at most one successor.
pub fn coarticulations(uses: &[ArmUse]) -> Vec<(usize, usize)> {
    let mut sorted: Vec<&ArmUse> = uses.iter().collect();
    sorted.sort_by(|a, b| a.start.total_cmp(&b.start).then(a.key.cmp(&b.key)));
    let mut pairs = Vec::new();
    for (i, a) in sorted.iter().enumerate() {
        // The next gesture that shares an arm with `a`.
        let Some(b) = sorted[i + 1..]
            .iter()
            .find(|b| a.hands.arms().iter().any(|arm| b.hands.uses(*arm)))
        else {
            continue;
        };
        let follows = b.start >= a.stroke_end - 1e-9;
        let before_rest = b.start < a.relax + a.retraction - 1e-9;
        if a.hands == b.hands && follows && before_rest {
            pairs.push((a.key, b.key));
        }
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(key: usize, options: HandOptions, start: f64, end: f64) -> ArmRequest {
        // The stroke ends halfway.
        ArmRequest {
            key,
            options,
            start,
            stroke_end: (start + end) / 2.0,
            end,
        }
    }

    const FREE: HandOptions = HandOptions::Either { prefer: None };

    /// Earlier blocks' gestures as `choose_arms` asks for them.
    fn before(uses: &[ArmUse]) -> impl Fn(Arm, f64) -> (f64, f64) + '_ {
        move |arm, t| {
            uses.iter()
                .filter(|u| u.hands.uses(arm) && u.start < t)
                .map(|u| (u.stroke_end.min(u.end), u.end))
                .fold((f64::NEG_INFINITY, f64::NEG_INFINITY), |a, b| {
                    (a.0.max(b.0), a.1.max(b.1))
                })
        }
    }

    #[test]
    fn free_hand_then_handedness_then_target_side() {
        let chosen = choose_arms(
            &[
                req(0, HandOptions::Fixed(Hands::One(Arm::Right)), 1.0, 3.0),
                req(1, FREE, 0.0, 2.0),
                req(2, FREE, 3.5, 5.8),
                req(
                    3,
                    HandOptions::Either {
                        prefer: Some(Arm::Left),
                    },
                    6.0,
                    7.0,
                ),
            ],
            Arm::Right,
            before(&[]),
        );
        // 0 holds the right arm from 1 to 3, so 1 (0 to 2) takes the left even
        // though it starts first. 2: both free again, the dominant one.
        // 3: both free, prefers the left.
        assert_eq!(
            chosen,
            [
                (0, Hands::One(Arm::Right)),
                (1, Hands::One(Arm::Left)),
                (2, Hands::One(Arm::Right)),
                (3, Hands::One(Arm::Left))
            ]
        );
        // With the fixed gesture starting first, the free one goes to the other hand.
        let chosen = choose_arms(
            &[
                req(0, HandOptions::Fixed(Hands::One(Arm::Right)), 0.0, 3.0),
                req(1, FREE, 1.0, 2.0),
            ],
            Arm::Right,
            before(&[]),
        );
        assert_eq!(chosen[1], (1, Hands::One(Arm::Left)));
        // Both busy: the arm that frees up first.
        let earlier = [
            ArmUse {
                key: 9,
                hands: Hands::One(Arm::Right),
                start: 0.0,
                stroke_end: 1.0,
                relax: 1.0,
                end: 5.0,
                retraction: 0.5,
            },
            ArmUse {
                key: 8,
                hands: Hands::One(Arm::Left),
                start: 0.0,
                stroke_end: 1.0,
                relax: 1.0,
                end: 3.0,
                retraction: 0.5,
            },
        ];
        let chosen = choose_arms(&[req(0, FREE, 0.5, 4.0)], Arm::Right, before(&earlier));
        assert_eq!(chosen[0].1, Hands::One(Arm::Left));
    }

    #[test]
    fn a_gesture_past_its_stroke_is_continued_on_the_same_arm() {
        // The left arm's gesture is retracting when the new one starts: the
        // new one continues the unit on the left although the right is free.
        let earlier = [ArmUse {
            key: 9,
            hands: Hands::One(Arm::Left),
            start: 0.0,
            stroke_end: 1.0,
            relax: 1.0,
            end: 2.0,
            retraction: 1.0,
        }];
        let chosen = choose_arms(&[req(0, FREE, 1.5, 3.0)], Arm::Right, before(&earlier));
        assert_eq!(chosen[0].1, Hands::One(Arm::Left));
        // Mid-stroke: the other arm.
        let chosen = choose_arms(&[req(0, FREE, 0.5, 3.0)], Arm::Right, before(&earlier));
        assert_eq!(chosen[0].1, Hands::One(Arm::Right));
        // A requested side wins over continuing.
        let chosen = choose_arms(
            &[req(
                0,
                HandOptions::Either {
                    prefer: Some(Arm::Right),
                },
                1.5,
                3.0,
            )],
            Arm::Right,
            before(&earlier),
        );
        assert_eq!(chosen[0].1, Hands::One(Arm::Right));
    }

    #[test]
    fn a_closely_following_gesture_takes_over_the_retraction() {
        let a = ArmUse {
            key: 0,
            hands: Hands::One(Arm::Right),
            start: 3.0,
            stroke_end: 3.9,
            relax: 4.0,
            end: 4.0,
            retraction: 0.8,
        };
        let b = ArmUse {
            key: 1,
            hands: Hands::One(Arm::Right),
            start: 4.0,
            stroke_end: 5.0,
            relax: 5.0,
            end: 5.8,
            retraction: 0.8,
        };
        assert_eq!(coarticulations(&[b, a]), [(0, 1)]);
        // Far apart: back to rest in between.
        let later = ArmUse { start: 6.0, ..b };
        assert!(coarticulations(&[a, later]).is_empty());
        // Another arm: no co-articulation.
        let left = ArmUse {
            hands: Hands::One(Arm::Left),
            ..b
        };
        assert!(coarticulations(&[a, left]).is_empty());
        // Starting during the earlier stroke is a take-over, not a co-articulation.
        let early = ArmUse { start: 3.5, ..b };
        assert!(coarticulations(&[a, early]).is_empty());
    }
}
