//! Two hands written as touching. A location names where the wrist centre is,
//! so two hands whose locations the notation puts on one point (palm on palm
//! at `LocCenter`, a stamp pressed into the other palm, two hands rubbing
//! against each other) would put one wrist inside the other arm. Where the
//! notation means contact, the two goals are moved apart along the line
//! between the palms until the wrists are a hand's thickness apart: the palms
//! then touch, as the author meant.
//!
//! Contact is read where, at one time, both arms have a location goal (a held
//! location, or the start or end of a movement), the two palms face each other
//! (each within 60° of the direction to the other hand) and the hands lie
//! within a hand's length of each other across that direction; or, whatever
//! the palms, where the two wrist goals are closer than a hand's thickness.
//! Hands written crossed by more than a hand's thickness are left as written.

use gestus_plan::{ConstraintKind, Movement, Side, TimeWindow, TimedConstraint};
use nalgebra::Vector3;

use super::layout::gap;

type V3 = Vector3<f64>;

/// Thickness of the hand across the palm at the knuckles, as a fraction of
/// stature (3.0 cm at 1.75 m; adult hands are 2.5–3.3 cm thick there, ANSUR
/// 1988 hand thickness at metacarpale III, our rounding). Two wrist centres
/// of touching palms are this far apart.
pub const HAND_THICKNESS: f64 = 0.017;

/// Length of the hand, wrist to middle fingertip, as a fraction of stature
/// (Drillis & Contini 1966, as the body's proportions): two hands farther
/// apart than this across the line between their palms cannot touch.
const HAND_LENGTH: f64 = 0.108;

/// Cosine of the largest angle between a palm's normal and the direction to
/// the other hand for the palms to count as facing each other (60°).
const FACING: f64 = 0.5;

/// Two times closer than this are one instant (seconds).
const SAME_TIME: f64 = 1e-6;

/// Which point of a constraint a location goal is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Which {
    /// A held location (the whole window).
    Held,
    Start,
    End,
}

/// One location goal of one arm: where the wrist is due, when.
#[derive(Debug, Clone, Copy)]
struct Goal {
    constraint: usize,
    which: Which,
    point: V3,
    /// The instant (start = end) or window during which it holds.
    when: TimeWindow,
}

fn goals(cs: &[TimedConstraint], side: Side) -> Vec<Goal> {
    let mut out = Vec::new();
    for (i, c) in cs.iter().enumerate().filter(|(_, c)| c.side == side) {
        let w = c.window;
        let at = |t: f64| TimeWindow::new(t, t);
        match &c.kind {
            ConstraintKind::HandLocation(p) => out.push(Goal {
                constraint: i,
                which: Which::Held,
                point: *p,
                when: w,
            }),
            ConstraintKind::Movement(m) => {
                if let Some(p) = m.start_point() {
                    out.push(Goal {
                        constraint: i,
                        which: Which::Start,
                        point: p,
                        when: at(w.start),
                    });
                }
                if let Some(p) = m.end_point() {
                    out.push(Goal {
                        constraint: i,
                        which: Which::End,
                        point: p,
                        when: at(w.end),
                    });
                }
            }
            _ => {}
        }
    }
    out
}

/// The palm normal of `side` in force at `when` (the nearest in time).
fn palm(cs: &[TimedConstraint], side: Side, when: &TimeWindow) -> Option<V3> {
    cs.iter()
        .filter(|c| c.side == side)
        .filter_map(|c| match c.kind {
            ConstraintKind::PalmNormal(n) => Some((gap(&c.window, when), n)),
            _ => None,
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, n)| n)
}

/// How far the right and the left goal must each move (right, left), when
/// the two hands touch.
fn separation(right: &Goal, left: &Goal, palms: (Option<V3>, Option<V3>), h: f64) -> Option<V3> {
    let thickness = HAND_THICKNESS * h;
    let between = left.point - right.point;
    // The palms facing each other give the line of contact: from the right
    // palm out of its face, into the left one.
    let facing = match palms {
        (Some(nr), Some(nl)) => (nr - nl)
            .try_normalize(1e-9)
            .filter(|d| nr.dot(d) >= FACING && -nl.dot(d) >= FACING),
        _ => None,
    };
    let d = match facing {
        Some(d) => {
            let along = between.dot(&d);
            let across = (between - d * along).norm();
            if along >= thickness || along < -thickness || across > HAND_LENGTH * h {
                return None;
            }
            d
        }
        None => {
            if between.norm() >= thickness {
                return None;
            }
            // Wrists on one point, palms not facing: apart along the line
            // between them, or across the body (the right hand to the right).
            between.try_normalize(1e-9).unwrap_or(V3::x())
        }
    };
    let along = between.dot(&d);
    Some(d * (0.5 * (thickness - along)))
}

/// Move the location goals of two touching hands a hand's thickness apart
/// (see the module comment). `stature` scales the hand. Returns how many
/// goals moved.
pub(super) fn separate_touching_hands(cs: &mut [TimedConstraint], stature: f64) -> usize {
    let right = goals(cs, Side::Right);
    let left = goals(cs, Side::Left);
    // The largest move asked of each goal (a held location can touch several
    // goals of the other hand; they ask the same move where the contact is
    // the same).
    let mut moves: Vec<(usize, Which, V3)> = Vec::new();
    let mut ask = |g: &Goal, v: V3| match moves
        .iter_mut()
        .find(|(c, e, _)| *c == g.constraint && *e == g.which)
    {
        Some(m) if m.2.norm() >= v.norm() => {}
        Some(m) => m.2 = v,
        None => moves.push((g.constraint, g.which, v)),
    };
    for r in &right {
        for l in &left {
            if gap(&r.when, &l.when) > SAME_TIME {
                continue;
            }
            let palms = (
                palm(cs, Side::Right, &r.when),
                palm(cs, Side::Left, &l.when),
            );
            if let Some(v) = separation(r, l, palms, stature) {
                ask(r, -v);
                ask(l, v);
            }
        }
    }
    for &(i, end, v) in &moves {
        let c = &mut cs[i];
        match &mut c.kind {
            ConstraintKind::HandLocation(p) => *p += v,
            ConstraintKind::Movement(m) => move_end(m, end, v),
            _ => {}
        }
    }
    moves.len()
}

/// Move the start or the end of a movement; the points between follow in
/// proportion to their place in the sequence, so the path keeps its shape.
fn move_end(m: &mut Movement, which: Which, v: V3) {
    let (start, via, last) = match m {
        Movement::Linear { start, end, .. } => (start, None, end),
        Movement::Curve {
            start, via, end, ..
        }
        | Movement::Via {
            start, via, end, ..
        } => (start, Some(via), end),
        Movement::Chop { .. } => return,
    };
    match which {
        Which::Start => {
            if let Some(s) = start {
                *s += v;
            }
        }
        Which::End | Which::Held => *last += v,
    }
    if let Some(via) = via {
        let n = via.len() as f64 + 1.0;
        for (k, p) in via.iter_mut().enumerate() {
            let f = (k as f64 + 1.0) / n;
            *p += v * if which == Which::Start { 1.0 - f } else { f };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(side: Side, t: (f64, f64), kind: ConstraintKind) -> TimedConstraint {
        TimedConstraint {
            side,
            window: TimeWindow::new(t.0, t.1),
            kind,
            group: 0,
            repetition: 0,
        }
    }

    const H: f64 = 1.75;

    #[test]
    fn palms_together_on_one_point_end_a_hand_thickness_apart() {
        let p = V3::new(0.0, 1.2, 0.3);
        let mut cs = vec![
            at(Side::Right, (1.0, 2.0), ConstraintKind::PalmNormal(V3::x())),
            at(Side::Left, (1.0, 2.0), ConstraintKind::PalmNormal(-V3::x())),
            at(
                Side::Right,
                (1.0, 1.5),
                ConstraintKind::Movement(Movement::Linear {
                    start: Some(V3::new(-0.3, 1.0, 0.2)),
                    end: p,
                }),
            ),
            at(
                Side::Left,
                (1.0, 1.5),
                ConstraintKind::Movement(Movement::Linear {
                    start: Some(V3::new(0.3, 1.0, 0.2)),
                    end: p,
                }),
            ),
            at(Side::Right, (1.5, 2.0), ConstraintKind::HandLocation(p)),
            at(Side::Left, (1.5, 2.0), ConstraintKind::HandLocation(p)),
        ];
        assert_eq!(separate_touching_hands(&mut cs, H), 4);
        let point = |c: &TimedConstraint| match &c.kind {
            ConstraintKind::HandLocation(p) => *p,
            ConstraintKind::Movement(m) => m.end_point().unwrap(),
            _ => unreachable!(),
        };
        for (r, l) in [(2, 3), (4, 5)] {
            let (pr, pl) = (point(&cs[r]), point(&cs[l]));
            // The right hand to the agent's right (−x), 3.0 cm apart, centred.
            assert!((pl - pr - V3::x() * HAND_THICKNESS * H).norm() < 1e-12);
            assert!(((pl + pr) * 0.5 - p).norm() < 1e-12);
        }
        // The starts, far apart, stay.
        let ConstraintKind::Movement(m) = &cs[2].kind else {
            unreachable!()
        };
        assert_eq!(m.start_point(), Some(V3::new(-0.3, 1.0, 0.2)));
    }

    #[test]
    fn hands_sliding_along_each_other_keep_apart_and_distant_hands_are_left() {
        // Palms facing across x; the right hand goes far while the left comes
        // near, both on the midline: every goal moves to ±1.5 cm.
        let (near, far) = (V3::new(0.0, 1.1, 0.2), V3::new(0.0, 1.1, 0.35));
        let mut cs = vec![
            at(Side::Right, (0.0, 1.0), ConstraintKind::PalmNormal(V3::x())),
            at(Side::Left, (0.0, 1.0), ConstraintKind::PalmNormal(-V3::x())),
            at(
                Side::Right,
                (0.0, 1.0),
                ConstraintKind::Movement(Movement::Linear {
                    start: Some(near),
                    end: far,
                }),
            ),
            at(
                Side::Left,
                (0.0, 1.0),
                ConstraintKind::Movement(Movement::Linear {
                    start: Some(far),
                    end: near,
                }),
            ),
        ];
        assert_eq!(separate_touching_hands(&mut cs, H), 4);
        for (i, sign) in [(2, -1.0), (3, 1.0)] {
            let ConstraintKind::Movement(m) = &cs[i].kind else {
                unreachable!()
            };
            for p in [m.start_point().unwrap(), m.end_point().unwrap()] {
                assert!((p.x - sign * 0.5 * HAND_THICKNESS * H).abs() < 1e-12, "{p}");
            }
        }
        // Hands a shoulder's width apart, palms facing: untouched.
        let mut cs = vec![
            at(Side::Right, (0.0, 1.0), ConstraintKind::PalmNormal(V3::x())),
            at(Side::Left, (0.0, 1.0), ConstraintKind::PalmNormal(-V3::x())),
            at(
                Side::Right,
                (0.0, 1.0),
                ConstraintKind::HandLocation(V3::new(-0.2, 1.1, 0.3)),
            ),
            at(
                Side::Left,
                (0.0, 1.0),
                ConstraintKind::HandLocation(V3::new(0.2, 1.1, 0.3)),
            ),
        ];
        let before = cs.clone();
        assert_eq!(separate_touching_hands(&mut cs, H), 0);
        assert_eq!(cs, before);
        // On one point but at different times: untouched.
        let mut cs = vec![
            at(Side::Right, (0.0, 1.0), ConstraintKind::HandLocation(near)),
            at(Side::Left, (1.5, 2.0), ConstraintKind::HandLocation(near)),
        ];
        assert_eq!(separate_touching_hands(&mut cs, H), 0);
    }

    #[test]
    fn a_hand_pressed_into_the_other_palm_rests_on_it() {
        // The left palm up, the right hand coming down onto it (palm facing
        // forward-left and down): apart along the line between the palms.
        let p = V3::new(0.1, 1.0, 0.3);
        let nr = V3::new(1.0, -1.0, 1.0).normalize();
        let mut cs = vec![
            at(Side::Left, (0.0, 3.0), ConstraintKind::PalmNormal(V3::y())),
            at(Side::Right, (0.0, 3.0), ConstraintKind::PalmNormal(nr)),
            at(Side::Left, (0.0, 3.0), ConstraintKind::HandLocation(p)),
            at(
                Side::Right,
                (1.0, 2.0),
                ConstraintKind::Movement(Movement::Linear {
                    start: Some(V3::new(-0.2, 1.5, 0.3)),
                    end: p,
                }),
            ),
        ];
        assert_eq!(separate_touching_hands(&mut cs, H), 2);
        let ConstraintKind::HandLocation(pl) = cs[2].kind else {
            unreachable!()
        };
        let ConstraintKind::Movement(m) = &cs[3].kind else {
            unreachable!()
        };
        let pr = m.end_point().unwrap();
        assert!(((pl - pr).norm() - HAND_THICKNESS * H).abs() < 1e-12);
        assert!(pr.y > pl.y, "the right hand rests on the left palm");
    }
}
