//! The performer: executes an animation queue forward in time, both arms
//! and every DOF track, frame by frame.

use std::sync::Arc;

use gestus_body::{DofId, Pose, Side};
use gestus_clip::Clip;

use super::arm_runtime::{Activity, ArmRuntime};
use super::formation::{Agreement, Shared};
use super::warnings::{inside_warning, unreachable_warning, Unreachable};
use super::{side_index, AnimationQueue};
use crate::clearance::BodyClearance;
use crate::error::{MotorError, MotorWarning};
use crate::ik::{ArmGoal, ArmIk};
use crate::track::{build_tracks, DofMove, Track};
use crate::wrist::WristProgram;

impl AnimationQueue {
    /// A performer that executes the queue from time 0.
    pub fn performer(&self) -> Performer<'_> {
        Performer::new(QueueRef::Borrowed(self))
    }

    /// Render the queue to a clip at `fps` frames per second, from 0 to the
    /// queue's end time (at least `min_duration`), with the warnings of the
    /// run.
    pub fn render(
        &self,
        fps: f64,
        min_duration: f64,
    ) -> Result<(Clip, Vec<MotorWarning>), MotorError> {
        let frames = self.frame_count(fps, min_duration)?;
        let mut clip = Clip::new(self.body.clone(), fps).map_err(|_| MotorError::FrameRate(fps))?;
        clip.frames.reserve(frames);
        let mut performer = self.performer();
        for i in 0..frames {
            let pose = performer.sample(i as f64 / fps).clone();
            clip.push(pose)
                .map_err(|e| MotorError::Plan(format!("frame {i}: {e}")))?;
        }
        Ok((clip, performer.finish()))
    }

    /// How many frames [`render`](AnimationQueue::render) makes at `fps`
    /// for at least `min_duration` seconds (frame `i` at `i / fps`), or why
    /// it refuses; for rendering frame by frame with a
    /// [`performer`](AnimationQueue::performer).
    pub fn frame_count(&self, fps: f64, min_duration: f64) -> Result<usize, MotorError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(MotorError::FrameRate(fps));
        }
        let end = self.end_time().max(min_duration);
        if !end.is_finite() {
            return Err(MotorError::Plan(
                "the programs end at a non-finite time".into(),
            ));
        }
        let frames = (end * fps - 1e-9).ceil().max(0.0);
        if frames > MAX_FRAMES {
            return Err(MotorError::Plan(format!(
                "the clip would have {frames:.0} frames ({end:.1} s at {fps} fps); at most {MAX_FRAMES:.0} are rendered"
            )));
        }
        Ok(frames as usize + 1)
    }
}

/// The queue a performer executes: borrowed, or shared by a live performer
/// and its copies (which add programs to their own runtime, not to it).
#[derive(Clone)]
pub(super) enum QueueRef<'a> {
    Borrowed(&'a AnimationQueue),
    Shared(Arc<AnimationQueue>),
}

impl std::ops::Deref for QueueRef<'_> {
    type Target = AnimationQueue;
    fn deref(&self) -> &AnimationQueue {
        match self {
            QueueRef::Borrowed(q) => q,
            QueueRef::Shared(q) => q,
        }
    }
}

/// Executes an [`AnimationQueue`] forward in time.
#[derive(Clone)]
pub struct Performer<'a> {
    pub(super) queue: QueueRef<'a>,
    pub(super) arms: [ArmRuntime; 2],
    pub(super) tracks: Vec<(DofId, Track)>,
    /// Tracks past their end whose final value is in the pose.
    pub(super) settled: Vec<bool>,
    /// Tracks on arm DOFs (they override the arm's posture).
    pub(super) on_arm: Vec<bool>,
    /// Tracks that drive DOFs above the arm chains (the trunk): the arms'
    /// bases then follow the pose every frame.
    pub(super) trunk_driven: bool,
    pub(super) pose: Pose,
    pub(super) last_t: Option<f64>,
    pub(super) warnings: Vec<MotorWarning>,
    /// Stroke durations the two arms of a coupled behaviour agreed on, by
    /// the first arm whose path started.
    pub(super) agreed: Vec<Agreement>,
    /// The body's capsules the arms keep clear of (None: not kept).
    pub(super) clearance: Option<BodyClearance>,
    /// DOF moves not yet started, in start order (programs added while
    /// running re-apply them after their own).
    pub(super) pending_moves: Vec<DofMove>,
    /// Programs were added while running: the queue alone no longer
    /// describes the performance, so it cannot restart.
    pub(super) extended: bool,
}

/// Longest clip [`AnimationQueue::render`] makes (a day at 120 fps).
pub const MAX_FRAMES: f64 = 10_368_000.0;

impl<'a> Performer<'a> {
    pub(super) fn new(queue_ref: QueueRef<'a>) -> Performer<'a> {
        let queue = &*queue_ref;
        let tracks = build_tracks(&queue.rest.q, &queue.moves);
        let mut pending_moves = queue.moves.clone();
        pending_moves.sort_by(|a, b| a.t0.total_cmp(&b.t0));
        let make_arm = |i: usize| {
            let model = queue.arms[i].clone();
            let mut programs = queue.arm_programs[i].clone();
            programs.sort_by(|a, b| a.start.total_cmp(&b.start));
            ArmRuntime {
                arm: if i == side_index(Side::Left) {
                    "left"
                } else {
                    "right"
                },
                base: model.base(&queue.body, &queue.rest),
                q: model.read(&queue.rest),
                ik: if queue.settings.shoulder_rhythm {
                    ArmIk::new(model)
                        .with_shoulder_rhythm()
                        .with_orientation_yield()
                } else {
                    ArmIk::new(model)
                },
                programs,
                next: 0,
                activity: Activity::Idle,
                behaviour: String::new(),
                wrist: WristProgram::new(queue.orientation_keys[i].clone()),
                unreachable: None,
                closed: Vec::new(),
                inside: Vec::new(),
                last_t: None,
                last_goal: None,
                last_state: None,
                joint_released: f64::NEG_INFINITY,
                comfort_onset: None,
                max_joint_speed: queue.settings.max_joint_speed,
            }
        };
        let arm_dofs: Vec<DofId> = queue.arms.iter().flat_map(|a| a.dofs).collect();
        // DOFs of the joints from the root to the arms' first joints.
        let mut above = Vec::new();
        for arm in &queue.arms {
            let mut j = queue.body.joints[arm.first_joint].parent;
            while let Some(id) = j {
                above.extend(queue.body.joints[id].dofs.clone());
                j = queue.body.joints[id].parent;
            }
        }
        let trunk_driven = tracks.iter().any(|(d, _)| above.contains(d));
        let arms = [make_arm(0), make_arm(1)];
        let pose = queue.rest.clone();
        Performer {
            arms,
            settled: vec![false; tracks.len()],
            on_arm: tracks.iter().map(|(d, _)| arm_dofs.contains(d)).collect(),
            tracks,
            trunk_driven,
            pose,
            last_t: None,
            warnings: Vec::new(),
            agreed: Vec::new(),
            clearance: queue
                .settings
                .clearance
                .then(|| BodyClearance::new(&queue.body)),
            pending_moves,
            extended: false,
            queue: queue_ref,
        }
    }

    /// The pose at time `t` (seconds). Times should not decrease; an earlier
    /// time restarts the performer from the beginning (one that was
    /// [`extend`](Performer::extend)ed gives the last pose again).
    pub fn sample(&mut self, t: f64) -> &Pose {
        if let Some(last) = self.last_t {
            if t < last {
                if self.extended {
                    return &self.pose;
                }
                let warnings = std::mem::take(&mut self.warnings);
                *self = Performer::new(self.queue.clone());
                self.warnings = warnings;
            }
        }
        let t = if t.is_finite() { t } else { 0.0 };
        let started = self.pending_moves.partition_point(|m| m.t0 <= t);
        self.pending_moves.drain(..started);
        // Tracks hold their first value before they start (the rest value
        // the pose already has) and their last after they end: only the
        // running ones are evaluated, and each once more when it ends.
        for (k, (dof, track)) in self.tracks.iter().enumerate() {
            if self.settled[k] {
                continue;
            }
            match (track.start_time(), track.end_time()) {
                (Some(start), Some(end)) if t >= start => {
                    self.pose.q[*dof] = track.value(t);
                    if t >= end && !self.on_arm[k] {
                        self.settled[k] = true;
                    }
                }
                _ => {}
            }
        }
        let queue = &*self.queue;
        if let Some(c) = &self.clearance {
            let [left, right] = c.for_pose(&queue.body, &self.pose);
            self.arms[0].ik.clearance = Some(left);
            self.arms[1].ik.clearance = Some(right);
        }
        for i in 0..2 {
            let (left, right) = self.arms.split_at_mut(1);
            let (arm, partner) = if i == 0 {
                (&mut left[0], &right[0])
            } else {
                (&mut right[0], &left[0])
            };
            if self.trunk_driven {
                arm.base = arm.ik.model.base(&queue.body, &self.pose);
                arm.last_state = None;
            }
            let mut shared = Shared {
                partner,
                agreed: &mut self.agreed,
            };
            arm.step(queue, t, &mut shared, &mut self.warnings);
            arm.ik.model.write(&arm.q, &mut self.pose);
        }
        // A keyframe track on an arm DOF overrides the arm's posture.
        for (k, (dof, track)) in self.tracks.iter().enumerate() {
            if self.on_arm[k] && track.start_time().is_some_and(|s| t >= s) {
                self.pose.q[*dof] = track.value(t);
            }
        }
        self.last_t = Some(t);
        &self.pose
    }

    /// The Cartesian goal an arm tracked at the last sample: the planned
    /// wrist position and hand orientation (None while the arm is in a
    /// joint-space move or at rest).
    pub fn arm_goal(&self, side: Side) -> Option<ArmGoal> {
        self.arms[side_index(side)].last_goal
    }

    /// The warnings so far, closing any open unreachable interval: one
    /// warning per behaviour and arm whose wrist goal was out of reach,
    /// naming the arm and every interval.
    pub fn finish(mut self) -> Vec<MotorWarning> {
        for arm in &mut self.arms {
            if let Some(u) = arm.unreachable.take() {
                arm.closed.push(u);
            }
            for i in std::mem::take(&mut arm.inside) {
                self.warnings.push(inside_warning(arm.arm, i));
            }
            let mut closed = std::mem::take(&mut arm.closed);
            while !closed.is_empty() {
                let behaviour = closed[0].behaviour.clone();
                let (same, rest): (Vec<Unreachable>, Vec<Unreachable>) =
                    closed.into_iter().partition(|u| u.behaviour == behaviour);
                self.warnings.push(unreachable_warning(&same));
                closed = rest;
            }
        }
        self.warnings
    }
}
