//! The animation queue (Kopp & Wachsmuth 2000, section 4.3): motor programs
//! on body parts, executed strictly on time.
//!
//! Programs are fed into one [`AnimationQueue`]; a [`Performer`] executes
//! them and gives the body's pose at any time. Body parts run in parallel:
//! each arm (a Cartesian wrist path tracked by inverse kinematics every
//! frame, or a joint-space move), each wrist's orientation, and every DOF
//! moved by a joint-space program (hand postures, head movements,
//! keyframes). A program that starts while another still drives the same
//! part takes over from the part's state at that instant with a transition
//! of second-order continuity:
//!
//! - a wrist path starting on a moving arm is formed by
//!   `gestus_trajectory::take_over` from the wrist's position, velocity and
//!   acceleration;
//! - a joint-space arm move starting on a moving arm is blended in from the
//!   arm's second-order extrapolation with the weight 10τ³ − 15τ⁴ + 6τ⁵;
//! - a DOF move starts from the DOF's value, velocity and acceleration
//!   ([`crate::track`]).
//!
//! Programs are instantiated when they start, from the state the body has
//! then (a joint-space retraction starts from whatever posture the tracking
//! left), so a performer runs forward in time: sampling an earlier time

use gestus_body::{Body, Pose, Side};
use gestus_trajectory::StrokeShape;

use crate::arm::Arm9;
use crate::error::MotorError;
use crate::track::DofMove;
use crate::wrist::OrientationKey;

mod arm_runtime;
mod formation;
mod live;
mod performer;
mod program;
mod settings;
mod speed_limit;
mod warnings;

pub use performer::{Performer, MAX_FRAMES};
pub use program::{ArmCommand, ArmProgram};
pub use settings::QueueSettings;

fn side_index(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

/// The central animation queue.
#[derive(Debug, Clone)]
pub struct AnimationQueue {
    body: Body,
    rest: Pose,
    arms: [Arm9; 2],
    arm_programs: [Vec<ArmProgram>; 2],
    orientation_keys: [Vec<OrientationKey>; 2],
    moves: Vec<DofMove>,
    /// Behaviours whose two arms' wrist paths keep one timing.
    coupled: Vec<String>,
    pub settings: QueueSettings,
}

impl AnimationQueue {
    /// An empty queue for `body`, everything at rest.
    pub fn new(body: &Body) -> Result<AnimationQueue, MotorError> {
        Ok(AnimationQueue {
            body: body.clone(),
            rest: body.rest_pose(),
            arms: [Arm9::new(body, Side::Left)?, Arm9::new(body, Side::Right)?],
            arm_programs: [Vec::new(), Vec::new()],
            orientation_keys: [Vec::new(), Vec::new()],
            moves: Vec::new(),
            coupled: Vec::new(),
            settings: QueueSettings::default(),
        })
    }

    pub fn body(&self) -> &Body {
        &self.body
    }

    /// The arm model of one side.
    pub fn arm(&self, side: Side) -> &Arm9 {
        &self.arms[side_index(side)]
    }

    /// The pose everything starts from and returns to.
    pub fn rest(&self) -> &Pose {
        &self.rest
    }

    pub fn add_arm(&mut self, program: ArmProgram) {
        self.arm_programs[side_index(program.side)].push(program);
    }

    pub fn add_orientation(&mut self, side: Side, key: OrientationKey) {
        self.orientation_keys[side_index(side)].push(key);
    }

    pub fn add_moves(&mut self, moves: impl IntoIterator<Item = DofMove>) {
        self.moves.extend(moves);
    }

    /// The two arms' wrist paths of `behaviour` that start together keep one
    /// timing: where an arm cannot keep the planned one, both take the
    /// longer of the two arms' own choices (crate::bimanual).
    pub fn couple(&mut self, behaviour: &str) {
        if !self.coupled.iter().any(|b| b == behaviour) {
            self.coupled.push(behaviour.to_string());
        }
    }

    /// Whether `behaviour`'s two arms keep one timing.
    pub fn is_coupled(&self, behaviour: &str) -> bool {
        self.coupled.iter().any(|b| b == behaviour)
    }

    pub fn arm_programs(&self, side: Side) -> &[ArmProgram] {
        &self.arm_programs[side_index(side)]
    }

    /// The orientation keys of one wrist, as added.
    pub fn orientation_keys(&self, side: Side) -> &[OrientationKey] {
        &self.orientation_keys[side_index(side)]
    }

    /// The joint-space DOF moves, as added.
    pub fn moves(&self) -> &[DofMove] {
        &self.moves
    }

    /// The latest time any program is expected to act.
    pub fn end_time(&self) -> f64 {
        let mut end = 0.0f64;
        for (i, programs) in self.arm_programs.iter().enumerate() {
            let mut sorted: Vec<&ArmProgram> = programs.iter().collect();
            sorted.sort_by(|a, b| a.start.total_cmp(&b.start));
            let mut at = Some(self.arms[i].wrist_position(
                &self.arms[i].base(&self.body, &self.rest),
                &self.arms[i].read(&self.rest),
            ));
            for p in sorted {
                end = end.max(p.expected_end(at));
                if let ArmCommand::Path { strokes } = &p.command {
                    at = strokes.last().map(|s| match s.shape {
                        StrokeShape::Linear { to } | StrokeShape::Curved { to, .. } => to,
                    });
                }
            }
        }
        for keys in &self.orientation_keys {
            for k in keys {
                end = end.max(k.reach);
            }
        }
        for m in &self.moves {
            end = end.max(m.t1);
        }
        end
    }
}
