//! gestus-motor: motor control of the gestus body (Kopp & Wachsmuth 2000,
//! sections 3.3, 4.2 and 4.3).
//!
//! - [`arm`]: a fixed-size kinematic model of each arm (7 or 9 DOF);
//! - [`ik`]: inverse kinematics as the paper's equation (1), with the comfort
//!   cost projected into the task's null space and joint limits respected;
//! - [`rhythm`]: the shoulder girdle following the humerus (scapulohumeral rhythm);
//! - [`clearance`]: the arm kept out of the body's capsules through the null space;
//! - [`bdjp`]: joint-space preparation and retraction with a bounded
//!   Cartesian deviation (Taylor 1979);
//! - [`wrist`], [`hand`], [`head`]: the wrist, hand and head motor systems;
//! - [`track`]: C2 scalar tracks with take-over;
//! - [`queue`]: the animation queue and its performer (the two arms of one
//!   gesture keep one timing);
//! - [`planner`]: the motor planner, MovementPlan → motor programs → clip
//!   ([`render`]).

pub mod arm;
pub mod bdjp;
mod bimanual;
pub mod clearance;
pub mod durations;
pub mod error;
pub mod hand;
pub mod head;
pub mod ik;
mod keyframes;
pub mod planner;
pub mod queue;
pub mod rhythm;
pub mod track;
pub mod wrist;

pub use arm::{Arm7, Arm9, ArmBase, ArmModel, ArmQ, ArmState};
pub use durations::{
    behaviour_spans, path_shortfalls, shortest_strokes, BehaviourSpan, PathShortfall,
};
pub use error::{MotorError, MotorWarning, WarningKind};
pub use ik::{
    ArmGoal, ArmIk, Comfort, ForceLaw, IkReport, IkSettings, OrientationGoal, OrientationYield,
};
pub use planner::{plan_programs, render, MotorPlanSettings};
pub use queue::{AnimationQueue, ArmCommand, ArmProgram, Performer, QueueSettings};
