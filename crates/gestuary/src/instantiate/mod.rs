//! Instantiation: a template, its bindings and a time window become a
//! `gestus_plan::MovementPlan` (Kopp & Wachsmuth §3.2: "deriving concrete
//! values for variable movement constraints and scheduling each constraint
//! of the gesture stroke by applying external temporal constraints …
//! and traversing the constraint tree").
//!
//! Three steps: resolve every symbol to body-frame geometry (expanding
//! symmetry and repetition), estimate each node's natural duration, then
//! lay the tree out over the stroke window — parallel children share their
//! parent's window, sequence children split it in proportion to their
//! natural durations, movement segments split their constraint's window in
//! proportion to their Fitts-law durations. Two hands written as touching
//! are then placed a hand's thickness apart (`contact`).

mod contact;
mod durations;
mod layout;
mod leaves;
mod request;
mod resolved;
mod tree;
mod values;

pub use durations::*;
pub use request::*;

use std::collections::{BTreeMap, BTreeSet};

use gestus_body::Body;
use gestus_notation::Egocentric;
use gestus_plan::{
    ConstraintKind, GazeInfluence, Limbs, MovementPlan, PlannedGaze, PlannedGesture, Side,
    SyncPoints, TimedConstraint,
};
use nalgebra::Vector3;

use crate::diagnostics::{GestuaryError, Warning};
use crate::template::*;

use durations::natural;
use layout::Emitter;
use resolved::*;
use values::Resolver;

type V3 = Vector3<f64>;

// ---------------------------------------------------------------- public

/// Instantiate a template into a plan. Values the file binds
/// (`<param name value>`) win over the request's bindings of the same
/// names: they are what the author wrote for this gesture.
pub fn instantiate(t: &GestureTemplate, req: &Request) -> Result<Instance, GestuaryError> {
    let ego = Egocentric::new(&req.body.proportions);
    let bindings = t.params.iter().fold(req.bindings.clone(), |b, p| {
        b.with(&p.name, Binding::Text(p.value.clone()))
    });
    let mut r = Resolver {
        file: &t.file,
        ego,
        bindings: &bindings,
        warnings: Vec::new(),
        last_location: [None, None],
        next_group: 0,
        symmetry_used: None,
    };
    let scope = t
        .constraints_scope
        .clone()
        .filter(|s| matches!(s, Scope::Arm(_)))
        .or_else(|| {
            t.scope
                .clone()
                .filter(|s| matches!(s, Scope::Arm(_) | Scope::Head | Scope::Face))
        });
    let ctx = Ctx {
        scope,
        default_arm: Side::Right,
        mirror: None,
        repetition: 0,
        expansion: 1,
        swap: req.default_arm == Side::Left,
    };
    let root = RNode::Par(r.nodes(&t.constraints, &ctx)?, None);
    let symmetry_used = r.symmetry_used;
    let mut warnings = std::mem::take(&mut r.warnings);

    let natural_duration = natural(&root).max(0.0);
    let natural_duration = if is_beat(t) && natural_duration > 0.0 {
        beat_stroke(natural_duration)
    } else {
        natural_duration
    };
    let rest = |side: Side| -> V3 {
        let p = &req.body.proportions;
        V3::new(
            -side_sign(side) * p.shoulder_width / 2.0,
            p.shoulder_height - p.arm_reach_to_wrist(),
            0.05,
        )
    };

    // Preparation estimate: from rest to the first location of each arm.
    let (s0, s1, fixed_sync) = match req.timing {
        Timing::Stroke { start, end } => (start, end.max(start), None),
        Timing::Sync(sp) => (sp.stroke_start, sp.stroke_end, Some(sp)),
        Timing::Own => match t.timing {
            Some((a, b)) => (a, b, None),
            None => (f64::NAN, f64::NAN, None),
        },
    };

    let mut em = Emitter {
        file: &t.file,
        id: req.id.clone(),
        body: req.body,
        origin: 0.0,
        constraints: Vec::new(),
        palms: Vec::new(),
        gazes: Vec::new(),
        keyframes: Vec::new(),
        keyframe_window: None,
        warnings: Vec::new(),
    };
    // Lay out once at time 0 to learn the first and last locations, then
    // at the real stroke window.
    em.emit(&root, (0.0, natural_duration));
    let first_last = first_last_locations(&em.constraints);
    let prep = [Side::Right, Side::Left]
        .iter()
        .filter_map(|s| {
            first_last
                .get(s)
                .map(|(f, _)| stroke_duration((f - rest(*s)).norm()))
        })
        .fold(0.0, f64::max)
        .max(MIN_TRANSITION_TIME);
    let retract = [Side::Right, Side::Left]
        .iter()
        .filter_map(|s| {
            first_last
                .get(s)
                .map(|(_, l)| stroke_duration((l - rest(*s)).norm()))
        })
        .fold(0.0, f64::max)
        .max(MIN_TRANSITION_TIME);
    let (s0, s1) = if s0.is_finite() {
        (s0, s1)
    } else {
        (prep, prep + natural_duration)
    };

    em.constraints.clear();
    em.palms.clear();
    em.gazes.clear();
    em.keyframes.clear();
    em.keyframe_window = None;
    em.warnings.clear();
    em.origin = s0;
    em.emit(&root, (s0, s1));
    em.resolve_palms();
    warnings.append(&mut em.warnings);
    let mut constraints = std::mem::take(&mut em.constraints);
    contact::separate_touching_hands(&mut constraints, req.body.stature());
    constraints.sort_by(|a, b| a.window.start.total_cmp(&b.window.start));

    // Limbs.
    let mut right = constraints.iter().any(|c| c.side == Side::Right);
    let mut left = constraints.iter().any(|c| c.side == Side::Left);
    for k in &em.keyframes {
        for tr in &k.tracks {
            right |= tr.dof.starts_with("r_");
            left |= tr.dof.starts_with("l_");
        }
    }
    let limbs = match (right, left) {
        (true, true) => match symmetry_used {
            Some((dominant, sym)) => Limbs::Both {
                dominant,
                symmetry: Some(sym),
            },
            None => Limbs::Both {
                dominant: req.default_arm,
                symmetry: None,
            },
        },
        (true, false) => Limbs::Right,
        (false, true) => Limbs::Left,
        (false, false) => Limbs::NoArm,
    };

    let has_movement = constraints
        .iter()
        .any(|c| matches!(c.kind, ConstraintKind::Movement(_)));
    let (kw_start, kw_end) = em.keyframe_window.unwrap_or((s0, s1));
    let sync = match fixed_sync {
        Some(sp) => sp,
        None => {
            let start = s0 - prep;
            let start = if start < 0.0 {
                warnings.push(Warning::new(
                    &t.file,
                    t.pos,
                    format!(
                        "{}: the preparation needs {prep:.2} s but the stroke starts at {s0:.2} s; it starts at 0 and is shortened",
                        req.id
                    ),
                ));
                0.0
            } else {
                start
            };
            let keyframe_only = constraints.is_empty() && !em.keyframes.is_empty();
            if keyframe_only {
                // A keyframed program carries its own preparation and
                // retraction in its frames.
                SyncPoints {
                    start: kw_start,
                    ready: kw_start,
                    stroke_start: kw_start,
                    stroke: (kw_start + kw_end) / 2.0,
                    stroke_end: kw_end,
                    relax: kw_end,
                    end: kw_end,
                }
            } else {
                let stroke = if has_movement && !t.point_stroke {
                    (s0 + s1) / 2.0
                } else {
                    s0
                };
                SyncPoints {
                    start: start.min(s0),
                    ready: s0,
                    stroke_start: s0,
                    stroke,
                    stroke_end: s1,
                    relax: s1,
                    end: s1 + retract,
                }
            }
        }
    };

    let mut plan = MovementPlan::default();
    for (i, (target, w)) in em.gazes.iter().enumerate() {
        let start = (w.start - 0.2).max(0.0).min(w.start);
        plan.gazes.push(PlannedGaze {
            id: if em.gazes.len() == 1 && constraints.is_empty() && em.keyframes.is_empty() {
                req.id.clone()
            } else {
                format!("{}_gaze{}", req.id, i + 1)
            },
            target: *target,
            influence: GazeInfluence::Head,
            sync: SyncPoints {
                start,
                ready: w.start,
                stroke_start: w.start,
                stroke: w.start,
                stroke_end: w.end,
                relax: w.end,
                end: w.end,
            },
        });
    }
    if !constraints.is_empty() || !em.keyframes.is_empty() {
        plan.gestures.push(PlannedGesture {
            id: req.id.clone(),
            source: Some(format!("{}:{} ({})", t.file, t.pos.line, t.id)),
            limbs,
            sync,
            constraints,
            keyframes: std::mem::take(&mut em.keyframes),
            point_stroke: t.point_stroke,
            stroke_profile: req.profile.or(t.profile).unwrap_or_else(|| kind_profile(t)),
        });
    }
    if plan.gestures.is_empty() && plan.gazes.is_empty() {
        warnings.push(Warning::new(
            &t.file,
            t.pos,
            format!(
                "{}: nothing the gestus body can perform remains of gesture `{}`",
                req.id, t.id
            ),
        ));
    }
    if let Err(e) = plan.validate() {
        return Err(GestuaryError::new(
            &t.file,
            t.pos,
            format!("internal: the plan of `{}` is inconsistent: {e}", t.id),
        ));
    }
    Ok(Instance { plan, warnings })
}

/// First and last wrist location of each arm in a laid-out plan.
fn first_last_locations(cs: &[TimedConstraint]) -> BTreeMap<Side, (V3, V3)> {
    let mut sorted: Vec<&TimedConstraint> = cs.iter().collect();
    sorted.sort_by(|a, b| a.window.start.total_cmp(&b.window.start));
    let mut out: BTreeMap<Side, (V3, V3)> = BTreeMap::new();
    for c in sorted {
        let (first, last) = match &c.kind {
            ConstraintKind::HandLocation(p) => (Some(*p), Some(*p)),
            ConstraintKind::Movement(m) => (m.start_point().or(m.end_point()), m.end_point()),
            _ => (None, None),
        };
        if let Some(f) = first {
            let e = out.entry(c.side).or_insert((f, f));
            if let Some(l) = last {
                e.1 = l;
            }
        }
    }
    out
}

/// Instantiate every gesture of an utterance with its own timing into one
/// plan. Ids are `<behaviorspec id>` or the gesture id, made unique.
pub fn instantiate_utterance(
    gestures: &[crate::reader::UtteranceGesture],
    body: &Body,
    bindings: &Bindings,
) -> Result<Instance, GestuaryError> {
    let mut plan = MovementPlan::default();
    let mut warnings = Vec::new();
    let mut used: BTreeSet<String> = BTreeSet::new();
    for (i, g) in gestures.iter().enumerate() {
        let base = g.behaviour.clone().unwrap_or_else(|| g.gesture.id.clone());
        let id = if used.contains(&base) {
            format!("{base}_{}", i + 1)
        } else {
            base
        };
        used.insert(id.clone());
        let mut req = Request::new(&id, body);
        req.bindings = bindings.clone();
        let inst = instantiate(&g.gesture, &req)?;
        plan.gestures.extend(inst.plan.gestures);
        plan.gazes.extend(inst.plan.gazes);
        warnings.extend(inst.warnings);
    }
    Ok(Instance { plan, warnings })
}
