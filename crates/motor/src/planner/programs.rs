//! A whole plan split into motor programs, gesture by gesture, arm by arm.

use gestus_body::Body;
use gestus_clip::Clip;
use gestus_plan::{Limbs, MovementPlan, PlannedGesture, Side};

use super::arm_plan::{plan_arm, ArmContext, ArmEnd};
use super::idx;
use super::preparation::{preparation_start, rest_wrist};
use super::settings::MotorPlanSettings;
use crate::bimanual::couple;
use crate::error::{MotorError, MotorWarning, WarningKind};
use crate::head::{gaze_moves, head_movement_moves};
use crate::keyframes::{keyframe_moves, keyframe_owners, KeyframeSpan};
use crate::queue::AnimationQueue;

/// Realise a plan: split it into motor programs, execute them and render a
/// clip at `fps` frames per second, from time 0 to the plan's end (or later
/// if a program needs longer). Warnings say what was done instead of what
/// the plan asked, where the two differ.
pub fn render(
    plan: &MovementPlan,
    body: &Body,
    fps: f64,
) -> Result<(Clip, Vec<MotorWarning>), MotorError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(MotorError::FrameRate(fps));
    }
    let (queue, mut warnings) = plan_programs(plan, body, &MotorPlanSettings::default())?;
    let (clip, more) = queue.render(fps, plan.end_time())?;
    warnings.extend(more);
    Ok((clip, warnings))
}

/// The motor programs of a plan, in an animation queue.
pub fn plan_programs(
    plan: &MovementPlan,
    body: &Body,
    settings: &MotorPlanSettings,
) -> Result<(AnimationQueue, Vec<MotorWarning>), MotorError> {
    plan.validate()
        .map_err(|e| MotorError::Plan(e.to_string()))?;
    let mut queue = AnimationQueue::new(body)?;
    let mut warnings = Vec::new();
    let mut gestures: Vec<&PlannedGesture> = plan.gestures.iter().collect();
    gestures.sort_by(|a, b| a.sync.start.total_cmp(&b.sync.start));
    // How each arm's last gesture ended.
    let mut last: [Option<ArmEnd>; 2] = [None, None];
    let owners = keyframe_owners(&gestures, settings);
    for (gi, g) in gestures.iter().enumerate() {
        let mut contexts = Vec::with_capacity(2);
        for side in arm_order(g) {
            if !g.constraints_for(side).any(|_| true) {
                continue;
            }
            let rest_wrist = rest_wrist(&queue, body, side);
            let next_start = gestures[gi + 1..]
                .iter()
                .find(|n| n.constraints_for(side).any(|_| true))
                .map(|n| {
                    preparation_start(&queue, body, n, side, settings)
                        .unwrap_or(n.sync.start)
                        .min(n.sync.start)
                });
            let own_start = preparation_start(&queue, body, g, side, settings)
                .unwrap_or(g.sync.start)
                .min(g.sync.start);
            let previous = last[idx(side)];
            let idle = previous.is_none_or(|p| p.retracted && p.free <= own_start + 1e-9);
            let ctx = ArmContext {
                body,
                side,
                gesture: g,
                settings,
                next_start,
                idle,
                // A take-over of a retraction starts on the way to rest
                // (where exactly is known only when it happens).
                from: match previous {
                    Some(p) if !idle && !p.retracted => p.last,
                    Some(_) if !idle => None,
                    _ => Some(rest_wrist),
                },
                earliest: match previous {
                    None => 0.0,
                    Some(p) if idle => p.free.max(0.0),
                    Some(p) => p.released,
                },
                hand_free: previous.map_or(0.0, |p| p.released),
            };
            contexts.push(ctx);
        }
        // Two arms of one gesture share their timing (crate::bimanual):
        // each is planned alone on a scratch queue to learn its own, then
        // both with the coupled one.
        let shared = match contexts.as_slice() {
            [a, b] if matches!(g.limbs, Limbs::Both { .. }) => {
                let mut scratch = queue.clone();
                let mut ignored = Vec::new();
                let (_, ta) = plan_arm(a, None, &mut scratch, &mut ignored);
                let (_, tb) = plan_arm(b, None, &mut scratch, &mut ignored);
                queue.couple(&g.id);
                Some(couple(&ta, &tb, settings.min_preparation))
            }
            _ => None,
        };
        for ctx in &contexts {
            let (end, _) = plan_arm(ctx, shared.as_ref(), &mut queue, &mut warnings);
            last[idx(ctx.side)] = Some(end);
        }
        for k in &g.keyframes {
            let outranked: Vec<&KeyframeSpan> = owners
                .iter()
                .filter(|o| o.gesture != gi && o.priority > k.priority.unwrap_or(0))
                .collect();
            keyframe_moves(body, g, k, settings, &outranked, &mut queue, &mut warnings);
        }
    }
    let rest = queue.rest().clone();
    for h in &plan.head_movements {
        let moves = head_movement_moves(body, h, &mut warnings)?;
        queue.add_moves(moves);
    }
    for gz in &plan.gazes {
        let moves = gaze_moves(body, &rest, gz, &mut warnings)?;
        queue.add_moves(moves);
    }
    for p in &plan.posture_shifts {
        warnings.push(MotorWarning {
            kind: WarningKind::Unsupported,
            behaviour: p.id.clone(),
            time: p.sync.start,
            message: format!(
                "posture shift to {} is not realised: the body keeps its stance",
                p.stance
            ),
            distance: 0.0,
        });
    }
    Ok((queue, warnings))
}

/// The order in which a gesture's arms are planned: the dominant one first.
fn arm_order(g: &PlannedGesture) -> [Side; 2] {
    match g.limbs {
        Limbs::Both {
            dominant: Side::Left,
            ..
        } => [Side::Left, Side::Right],
        _ => [Side::Right, Side::Left],
    }
}
