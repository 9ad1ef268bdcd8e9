//! A performer that takes more programs while it runs (a live timeline).
//!
//! A program added for a time after the performer's last sample is started
//! exactly as it would have been had it been in the queue from the start:
//! arm programs and orientation keys are inserted after those that start
//! at the same time or earlier, and a DOF's track keeps the moves that
//! started before the earliest new one and applies the rest again in start
//! order (the order [`build_tracks`](crate::track::build_tracks) uses). So a
//! live timeline costs the time of what is added, not of what ran before,
//! and a copy of the performer (a checkpoint) costs only what is still to
//! come once [`Performer::forget_past`] has run.

use std::sync::Arc;

use gestus_body::{DofId, Pose, Side};

use super::performer::QueueRef;
use super::warnings::{inside_warning, unreachable_warning, InsideBody, Unreachable};
use super::{side_index, AnimationQueue, ArmCommand, ArmProgram, Performer};
use crate::error::{MotorError, MotorWarning};
use crate::track::{DofMove, Track};

impl AnimationQueue {
    /// A performer that owns this queue and accepts more programs as it
    /// runs ([`Performer::extend`]); copies of it share the queue.
    pub fn into_performer(self) -> Performer<'static> {
        Performer::new(QueueRef::Shared(Arc::new(self)))
    }
}

impl Performer<'_> {
    /// Time of the last sample (None before the first).
    pub fn last_time(&self) -> Option<f64> {
        self.last_t
    }

    /// The pose of the last sample (the rest pose before the first).
    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    /// The arm DOFs of one side (the queue's 9-DOF arm chain).
    pub fn arm_dofs(&self, side: Side) -> [DofId; 9] {
        self.queue.arms[side_index(side)].dofs
    }

    /// Adds every program of `more`, `offset` seconds later. Each must start
    /// after the last sample; otherwise nothing is added and the error says
    /// which.
    pub fn extend(&mut self, more: &AnimationQueue, offset: f64) -> Result<(), MotorError> {
        let after = self.last_t.unwrap_or(f64::NEG_INFINITY);
        let too_early = |start: f64, what: &str, behaviour: &str| {
            if start + offset > after {
                Ok(())
            } else {
                Err(MotorError::Plan(format!(
                    "{what} of {behaviour} would start at {:.4} s, not after the last frame at {after:.4} s",
                    start + offset
                )))
            }
        };
        for side in 0..2 {
            for p in &more.arm_programs[side] {
                too_early(p.start, "an arm program", &p.behaviour)?;
            }
            for k in &more.orientation_keys[side] {
                too_early(k.start, "an orientation key", &k.behaviour)?;
            }
        }
        for m in &more.moves {
            too_early(m.t0, "a DOF move", "a program")?;
        }
        for (side, programs) in more.arm_programs.iter().enumerate() {
            for p in programs {
                self.add_arm(shifted_program(p, offset), side);
            }
        }
        for (side, keys) in more.orientation_keys.iter().enumerate() {
            for k in keys {
                let mut k = k.clone();
                k.start += offset;
                k.reach += offset;
                self.arms[side].wrist.add(k);
            }
        }
        let moves: Vec<DofMove> = more
            .moves
            .iter()
            .map(|m| DofMove {
                t0: m.t0 + offset,
                t1: m.t1 + offset,
                ..*m
            })
            .collect();
        self.add_moves(moves);
        self.extended = true;
        Ok(())
    }

    fn add_arm(&mut self, program: ArmProgram, side: usize) {
        let arm = &mut self.arms[side];
        let at = arm.next + arm.programs[arm.next..].partition_point(|p| p.start <= program.start);
        arm.programs.insert(at, program);
    }

    /// Adds moves that start after the last sample: each DOF they touch
    /// keeps its moves before the earliest of them and applies the rest
    /// (the pending ones first at equal starts) again in start order.
    fn add_moves(&mut self, moves: Vec<DofMove>) {
        if moves.is_empty() {
            return;
        }
        self.pending_moves.extend(moves.iter().copied());
        // Stable: at equal starts the moves given earlier come first.
        self.pending_moves.sort_by(|a, b| a.t0.total_cmp(&b.t0));
        let mut dofs: Vec<DofId> = moves.iter().map(|m| m.dof).collect();
        dofs.sort_unstable();
        dofs.dedup();
        for dof in dofs {
            let cut = moves
                .iter()
                .filter(|m| m.dof == dof)
                .map(|m| m.t0)
                .fold(f64::INFINITY, f64::min);
            let k = match self.tracks.binary_search_by_key(&dof, |(d, _)| *d) {
                Ok(k) => k,
                Err(k) => {
                    let track = Track::new(self.queue.rest.q[dof]);
                    let on_arm = self.queue.arms.iter().any(|a| a.dofs.contains(&dof));
                    self.tracks.insert(k, (dof, track));
                    self.settled.insert(k, false);
                    self.on_arm.insert(k, on_arm);
                    k
                }
            };
            let track = &mut self.tracks[k].1;
            track.truncate(cut);
            for m in self
                .pending_moves
                .iter()
                .filter(|m| m.dof == dof && m.t0 >= cut)
            {
                if m.linear {
                    track.linear_to(m.t0, m.t1, m.target);
                } else {
                    track.move_to(m.t0, m.t1, m.target);
                }
            }
            self.settled[k] = false;
        }
        self.trunk_driven = self.trunk_driven || self.drives_trunk();
    }

    /// Whether a track drives a DOF above the arm chains.
    fn drives_trunk(&self) -> bool {
        let body = &self.queue.body;
        self.queue.arms.iter().any(|arm| {
            let mut j = body.joints[arm.first_joint].parent;
            while let Some(id) = j {
                if body.joints[id]
                    .dofs
                    .clone()
                    .any(|d| self.tracks.binary_search_by_key(&d, |(t, _)| *t).is_ok())
                {
                    return true;
                }
                j = body.joints[id].parent;
            }
            false
        })
    }

    /// Drops every arm program, orientation key and DOF move that has not
    /// started by the last sample (what runs goes on).
    pub fn cancel_pending(&mut self) {
        let after = self.last_t.unwrap_or(f64::NEG_INFINITY);
        for arm in &mut self.arms {
            arm.programs.truncate(arm.next);
            arm.wrist.cancel_pending();
        }
        for (_, track) in &mut self.tracks {
            track.cancel_after(after);
        }
        self.pending_moves.clear();
        self.extended = true;
    }

    /// Drops what of one arm has not started and starts at or after `from`:
    /// its arm programs, its wrist's orientation keys and the moves of
    /// `dofs` (its hand's, say).
    pub fn cancel_part(&mut self, side: Side, from: f64, dofs: &[DofId]) {
        let from = from.max(self.last_t.map_or(f64::NEG_INFINITY, |t| t + 1e-12));
        let arm = &mut self.arms[side_index(side)];
        let keep = arm.next + arm.programs[arm.next..].partition_point(|p| p.start < from);
        arm.programs.truncate(keep);
        arm.wrist.cancel_from(from);
        self.pending_moves
            .retain(|m| !(m.t0 >= from && dofs.contains(&m.dof)));
        for (dof, track) in &mut self.tracks {
            if dofs.contains(dof) {
                // The moves left from `from` on were just removed.
                track.truncate(from);
            }
        }
    }

    /// DOFs whose track still moves after the last sample.
    pub fn moving_dofs(&self) -> Vec<DofId> {
        let after = self.last_t.unwrap_or(f64::NEG_INFINITY);
        self.tracks
            .iter()
            .filter(|(_, t)| t.end_time().is_some_and(|end| end > after))
            .map(|(d, _)| *d)
            .collect()
    }

    /// Forgets what no later sample needs (started programs and keys,
    /// moves a later one has taken over), so copying the performer costs
    /// only what is still to come.
    pub fn forget_past(&mut self) {
        let Some(after) = self.last_t else {
            return;
        };
        for arm in &mut self.arms {
            arm.programs.drain(..arm.next);
            arm.next = 0;
            arm.wrist.forget_started();
        }
        for (_, track) in &mut self.tracks {
            track.forget_before(after);
        }
    }

    /// The warnings that can no longer grow: those of the runs so far, and
    /// every out-of-reach warning of a behaviour an arm has left (one per
    /// behaviour and arm, as [`Performer::finish`] gives them).
    pub fn take_warnings(&mut self) -> Vec<MotorWarning> {
        let mut out = std::mem::take(&mut self.warnings);
        for arm in &mut self.arms {
            let current = arm.behaviour.clone();
            let (inside, still): (Vec<InsideBody>, Vec<InsideBody>) =
                std::mem::take(&mut arm.inside)
                    .into_iter()
                    .partition(|i| i.behaviour != current);
            arm.inside = still;
            out.extend(inside.into_iter().map(|i| inside_warning(arm.arm, i)));
            let (mut done, open): (Vec<Unreachable>, Vec<Unreachable>) =
                std::mem::take(&mut arm.closed)
                    .into_iter()
                    .partition(|u| u.behaviour != current);
            arm.closed = open;
            while !done.is_empty() {
                let behaviour = done[0].behaviour.clone();
                let (same, rest): (Vec<Unreachable>, Vec<Unreachable>) =
                    done.into_iter().partition(|u| u.behaviour == behaviour);
                out.push(unreachable_warning(&same));
                done = rest;
            }
        }
        out
    }
}

fn shifted_program(p: &ArmProgram, offset: f64) -> ArmProgram {
    let mut p = p.clone();
    p.start += offset;
    if let ArmCommand::Joint { end, .. } = &mut p.command {
        *end += offset;
    }
    p
}
