//! One arm in a performance: the program driving it (a joint-space move, a
//! tracked wrist path, a hold), its posture frame by frame, and how a new
//! program takes over from the state the arm has when it starts.

use gestus_trajectory::{Composition, KinematicState, Trajectory, TrajectoryError};
use nalgebra::Vector3;

use super::formation::{form_coupled_path, form_path, Formation, Partner, Shared};
use super::speed_limit::limit_speed;
use super::warnings::{InsideBody, Unreachable, CONTACT_DEPTH};
use super::{AnimationQueue, ArmCommand, ArmProgram};
use crate::arm::{ArmBase, ArmQ, ArmState};
use crate::bdjp::{bdjp, JointPath};
use crate::error::{MotorWarning, WarningKind};
use crate::ik::{ArmGoal, ArmIk, OrientationGoal};
use crate::track::smoothstep5;
use crate::wrist::WristProgram;

/// A second-order extrapolation blended out over a joint-space take-over.
#[derive(Debug, Clone, Copy)]
pub(super) struct Blend {
    pub(super) t0: f64,
    pub(super) duration: f64,
    pub(super) q: ArmQ<9>,
    pub(super) v: ArmQ<9>,
    pub(super) a: ArmQ<9>,
}

#[derive(Debug, Clone)]
pub(super) enum Activity {
    /// Not driven: the arm keeps its posture.
    Idle,
    Joint {
        path: Box<JointPath<9>>,
        blend: Option<Box<Blend>>,
        /// Hold the reached wrist position afterwards (a preparation);
        /// otherwise rest (a retraction).
        hold_after: bool,
    },
    Path {
        trajectory: Box<Trajectory>,
    },
    Hold {
        position: Vector3<f64>,
    },
}

#[derive(Clone)]
pub(super) struct ArmRuntime {
    /// "right" or "left", for messages.
    pub(super) arm: &'static str,
    /// Intervals with the wrist goal inside the body (reported by `finish`).
    pub(super) inside: Vec<InsideBody>,
    pub(super) ik: ArmIk<9>,
    pub(super) base: ArmBase,
    pub(super) q: ArmQ<9>,
    pub(super) programs: Vec<ArmProgram>,
    pub(super) next: usize,
    pub(super) activity: Activity,
    pub(super) behaviour: String,
    pub(super) wrist: WristProgram,
    pub(super) unreachable: Option<Unreachable>,
    /// Unreachable intervals that have ended (reported by `finish`).
    pub(super) closed: Vec<Unreachable>,
    pub(super) last_t: Option<f64>,
    /// The Cartesian goal tracked at the last sample (None in joint space).
    pub(super) last_goal: Option<ArmGoal>,
    /// Forward kinematics of `q` after the last tracking frame; cleared
    /// whenever `q` or the base changes otherwise.
    pub(super) last_state: Option<ArmState<9>>,
    /// When the last joint-space move ended (orientation keys wait for it).
    pub(super) joint_released: f64,
    /// The kind of orientation goal tracked and since when (the comfort
    /// flow's onset); None when not tracking.
    pub(super) comfort_onset: Option<(u8, f64)>,
    /// The queue's [`super::QueueSettings::max_joint_speed`].
    pub(super) max_joint_speed: f64,
}

const DIFF_STEP: f64 = 2e-3;
/// How long the comfort flow takes to set in, seconds (about its own time
/// constant, 1/γ = 0.25 s).
const COMFORT_ONSET: f64 = 0.25;
/// Below these the arm counts as at rest when a program starts (a new path
/// is then composed from rest instead of taking over), m/s and m/s².
const MOVING_SPEED: f64 = 1e-3;
const MOVING_ACCELERATION: f64 = 1e-2;

fn zero_state(position: Vector3<f64>) -> KinematicState {
    KinematicState {
        position,
        velocity: Vector3::zeros(),
        acceleration: Vector3::zeros(),
    }
}

impl ArmRuntime {
    pub(super) fn step(
        &mut self,
        queue: &AnimationQueue,
        t: f64,
        shared: &mut Shared,
        warnings: &mut Vec<MotorWarning>,
    ) {
        // Start every program and orientation key due by t, in time order.
        loop {
            let program = self
                .programs
                .get(self.next)
                .map(|p| p.start)
                .filter(|&s| s <= t);
            let key = self.key_due().filter(|&s| s <= t);
            match (program, key) {
                (Some(p), Some(k)) if k < p => self.start_key(k),
                (Some(p), _) => {
                    let program = self.programs[self.next].clone();
                    self.next += 1;
                    self.start_program(queue, &program, p, shared, warnings);
                }
                (None, Some(k)) => self.start_key(k),
                (None, None) => break,
            }
        }
        let dt = self.last_t.map_or(0.0, |l| (t - l).max(0.0));
        self.last_t = Some(t);
        self.last_goal = None;
        match &self.activity {
            Activity::Idle => self.comfort_onset = None,
            Activity::Joint {
                path,
                blend,
                hold_after,
            } => {
                self.q = joint_posture(path, blend.as_deref(), t);
                self.last_state = None;
                self.comfort_onset = None;
                if t >= path.t1 {
                    self.joint_released = path.t1;
                    self.activity = if *hold_after {
                        Activity::Hold {
                            position: self.ik.model.wrist_position(&self.base, &self.q),
                        }
                    } else {
                        Activity::Idle
                    };
                }
            }
            Activity::Path { trajectory } => {
                let goal = ArmGoal {
                    position: trajectory.position(t),
                    orientation: self.wrist.goal(t),
                };
                self.track(queue, goal, t, dt);
            }
            Activity::Hold { position } => {
                let goal = ArmGoal {
                    position: *position,
                    orientation: self.wrist.goal(t),
                };
                self.track(queue, goal, t, dt);
            }
        }
    }

    pub(super) fn track(&mut self, queue: &AnimationQueue, goal: ArmGoal, t: f64, dt: f64) {
        let goal = self.outside_body(goal, t);
        self.last_goal = Some(goal);
        let kind = orientation_kind(&goal.orientation);
        if self.comfort_onset.is_none_or(|(k, _)| k != kind) {
            self.comfort_onset = Some((kind, t));
        }
        let comfort_dt = dt * self.comfort_weight(&goal, t);
        let before = self.q;
        let r = self.ik.track(
            &self.base,
            &goal,
            &mut self.q,
            comfort_dt,
            &mut self.last_state,
        );
        if limit_speed(
            &self.ik,
            &self.base,
            &goal,
            &before,
            &mut self.q,
            dt,
            self.max_joint_speed,
        ) {
            self.last_state = None;
        }
        let missed = !r.reached
            && (r.position_error > queue.settings.unreachable_distance
                || r.angle_error > queue.settings.unreachable_angle);
        if missed {
            let u = self.unreachable.get_or_insert(Unreachable {
                since: t,
                until: t,
                distance: 0.0,
                angle: 0.0,
                behaviour: self.behaviour.clone(),
                arm: self.arm,
            });
            u.until = t;
            u.distance = u.distance.max(r.position_error);
            u.angle = u.angle.max(r.angle_error);
        } else if let Some(u) = self.unreachable.take() {
            self.closed.push(u);
        }
    }

    /// The goal with its position moved out of the body onto its surface
    /// (the arm cannot go there; a path through the chest slides along it),
    /// remembering when it was deeper than contact for the warning.
    pub(super) fn outside_body(&mut self, goal: ArmGoal, t: f64) -> ArmGoal {
        let Some(clearance) = &self.ik.clearance else {
            return goal;
        };
        let (position, moved) = clearance.surface_goal(&goal.position);
        if let Some(m) = moved.filter(|m| m.depth > CONTACT_DEPTH) {
            match self.inside.last_mut() {
                Some(i) if i.behaviour == self.behaviour && t - i.until < 0.1 => {
                    i.until = t;
                    if m.depth > i.depth {
                        (i.depth, i.part) = (m.depth, m.part);
                    }
                }
                _ => self.inside.push(InsideBody {
                    since: t,
                    until: t,
                    depth: m.depth,
                    part: m.part,
                    behaviour: self.behaviour.clone(),
                }),
            }
        }
        ArmGoal { position, ..goal }
    }

    /// When the next orientation key can start: at its start time, but not
    /// while a joint-space move drives the arm (the move ignores wrist
    /// goals; a preparation ends on its goal's orientation by itself), so a
    /// key due then starts when the move ends or is taken over, from the
    /// hand's frame at that time.
    pub(super) fn key_due(&self) -> Option<f64> {
        let start = self.wrist.next_start()?;
        Some(match &self.activity {
            Activity::Joint { path, .. } => start.max(path.t1),
            _ => start.max(self.joint_released),
        })
    }

    pub(super) fn start_key(&mut self, at: f64) {
        let q = match &self.activity {
            Activity::Joint { path, blend, .. } => joint_posture(path, blend.as_deref(), at),
            _ => self.q,
        };
        let frame = self.ik.model.forward(&self.base, &q).rotation;
        self.wrist.start_next_at(&self.ik.model, &frame, at);
        if matches!(self.activity, Activity::Idle) {
            self.activity = Activity::Hold {
                position: self.ik.model.wrist_position(&self.base, &self.q),
            };
        }
    }

    /// The tracking goal of a Cartesian activity at `t`.
    pub(super) fn tracking_goal(&self, t: f64) -> Option<ArmGoal> {
        let position = match &self.activity {
            Activity::Path { trajectory } => trajectory.position(t),
            Activity::Hold { position } => *position,
            Activity::Idle | Activity::Joint { .. } => return None,
        };
        Some(ArmGoal {
            position,
            orientation: self.wrist.goal(t),
        })
    }

    /// The posture the current activity gives at `t` when it continues from
    /// posture `q` (with forward kinematics `last`, if known) at `from`:
    /// a Cartesian activity tracks on with its comfort flow over `t − from`,
    /// exactly as a frame at `t` would; a joint-space one is evaluated.
    pub(super) fn continued(
        &self,
        q: &ArmQ<9>,
        last: &mut Option<ArmState<9>>,
        from: f64,
        t: f64,
    ) -> ArmQ<9> {
        match &self.activity {
            Activity::Idle => *q,
            Activity::Joint { path, blend, .. } => {
                *last = None;
                joint_posture(path, blend.as_deref(), t)
            }
            Activity::Path { .. } | Activity::Hold { .. } => {
                let mut q = *q;
                if let Some(goal) = self.tracking_goal(t) {
                    let span = (t - from).max(0.0);
                    let dt = span * self.comfort_weight(&goal, t);
                    let before = q;
                    self.ik.track(&self.base, &goal, &mut q, dt, last);
                    if limit_speed(
                        &self.ik,
                        &self.base,
                        &goal,
                        &before,
                        &mut q,
                        span,
                        self.max_joint_speed,
                    ) {
                        *last = None;
                    }
                }
                q
            }
        }
    }

    /// How much of the comfort flow acts at `t`: it sets in smoothly
    /// (10τ³ − 15τ⁴ + 6τ⁵ over [`COMFORT_ONSET`]) whenever tracking starts
    /// or the kind of orientation goal changes — the task's null space then
    /// changes at once, and a flow at full rate would start the arm moving
    /// along the new freedom with a jump in joint velocity.
    pub(super) fn comfort_weight(&self, goal: &ArmGoal, t: f64) -> f64 {
        match self.comfort_onset {
            Some((kind, since)) if kind == orientation_kind(&goal.orientation) => {
                smoothstep5((t - since) / COMFORT_ONSET)
            }
            _ => 0.0,
        }
    }

    /// The wrist's kinematic state at `t` under the current activity.
    pub(super) fn wrist_state(&self, t: f64, q_at_t: &ArmQ<9>) -> KinematicState {
        let model = &self.ik.model;
        match &self.activity {
            Activity::Idle | Activity::Hold { .. } => {
                zero_state(model.wrist_position(&self.base, q_at_t))
            }
            Activity::Path { trajectory } => trajectory.sample(t),
            Activity::Joint { path, .. } if t >= path.t1 => {
                zero_state(model.wrist_position(&self.base, q_at_t))
            }
            Activity::Joint { path, blend, .. } => {
                let h = DIFF_STEP;
                let x = |s: f64| {
                    model.wrist_position(&self.base, &joint_posture(path, blend.as_deref(), s))
                };
                let (xm, x0, xp) = (x(t - h), x(t), x(t + h));
                KinematicState {
                    position: x0,
                    velocity: (xp - xm) / (2.0 * h),
                    acceleration: (xp - x0 * 2.0 + xm) / (h * h),
                }
            }
        }
    }

    pub(super) fn start_program(
        &mut self,
        queue: &AnimationQueue,
        program: &ArmProgram,
        ts: f64,
        shared: &mut Shared,
        warnings: &mut Vec<MotorWarning>,
    ) {
        if let Some(u) = self.unreachable.take() {
            self.closed.push(u);
        }
        self.behaviour = program.behaviour.clone();
        // The arm's posture at the start, continuing what drives it now
        // from the last frame, so the new program starts where the old one
        // would have been.
        let from = self.last_t.unwrap_or(ts);
        let mut last = self.last_state.take();
        let q_s = self.continued(&self.q.clone(), &mut last, from, ts);
        let state = self.wrist_state(ts, &q_s);
        if matches!(self.activity, Activity::Joint { .. }) {
            self.joint_released = ts;
        }
        let moving =
            state.velocity.norm() > MOVING_SPEED || state.acceleration.norm() > MOVING_ACCELERATION;
        match &program.command {
            ArmCommand::Path { strokes } => {
                let formation = Formation {
                    queue,
                    state: &state,
                    moving,
                    program,
                    ts,
                };
                let trajectory = if queue.is_coupled(&program.behaviour) {
                    form_coupled_path(&formation, strokes, shared, warnings)
                } else {
                    form_path(&formation, strokes, warnings)
                };
                self.q = q_s;
                self.last_state = last;
                self.last_t = Some(ts);
                self.activity = match trajectory {
                    Some(trajectory) => Activity::Path {
                        trajectory: Box::new(trajectory),
                    },
                    None => Activity::Hold {
                        position: state.position,
                    },
                };
            }
            ArmCommand::Joint { end, goal } => {
                let q1 = match goal {
                    None => self.ik.model.rest_q(),
                    Some(goal) => {
                        let mut q1 = q_s;
                        self.ik.solve_global(&self.base, goal, &mut q1);
                        // End on the posture the tracking that follows
                        // settles on, so its comfort flow has nothing to do
                        // when it takes over.
                        let r = self.ik.settle(&self.base, goal, &mut q1);
                        let missed = !r.reached
                            && (r.position_error > queue.settings.unreachable_distance
                                || r.angle_error > queue.settings.unreachable_angle);
                        if missed {
                            warnings.push(MotorWarning {
                                kind: WarningKind::Unreachable,
                                behaviour: program.behaviour.clone(),
                                time: *end,
                                message: format!(
                                    "{} arm's preparation goal out of reach: the arm goes to the \
                                     nearest posture (wrist {:.1} mm and {:.1}° from its goal)",
                                    self.arm,
                                    r.position_error * 1000.0,
                                    r.angle_error.to_degrees()
                                ),
                                distance: r.position_error,
                            });
                        }
                        q1
                    }
                };
                let end = end.max(ts);
                let (path, _report) = bdjp(
                    &self.ik,
                    &self.base,
                    &q_s,
                    &q1,
                    ts,
                    end,
                    queue.settings.bdjp_bound,
                );
                let blend = if moving {
                    // The arm's joint velocity and acceleration at the start:
                    // the old activity continued for two short steps
                    // (one-sided differences, second order in the velocity).
                    let h = DIFF_STEP;
                    let q_p1 = self.continued(&q_s, &mut last, ts, ts + h);
                    let q_p2 = self.continued(&q_p1, &mut last, ts + h, ts + 2.0 * h);
                    Some(Box::new(Blend {
                        t0: ts,
                        duration: queue.settings.joint_blend.min(0.5 * (end - ts)),
                        q: q_s,
                        v: (q_p1 * 4.0 - q_s * 3.0 - q_p2) / (2.0 * h),
                        a: (q_s - q_p1 * 2.0 + q_p2) / (h * h),
                    }))
                } else {
                    None
                };
                self.q = q_s;
                self.last_state = None;
                self.comfort_onset = None;
                self.activity = Activity::Joint {
                    path: Box::new(path),
                    blend,
                    hold_after: goal.is_some(),
                };
            }
        }
    }
}

impl Partner for ArmRuntime {
    /// How this arm's pending wrist path of `behaviour` starting at `ts`
    /// would be formed, from this arm's activity continued to `ts` (for
    /// the other arm of a coupled behaviour); `None` if it has none.
    fn path_from(
        &self,
        queue: &AnimationQueue,
        behaviour: &str,
        ts: f64,
    ) -> Option<Result<(Composition, Option<TrajectoryError>), TrajectoryError>> {
        let program = self.programs[self.next..]
            .iter()
            .find(|p| p.behaviour == behaviour && (p.start - ts).abs() < 1e-9)?;
        let ArmCommand::Path { strokes } = &program.command else {
            return None;
        };
        if strokes.is_empty() {
            return None;
        }
        let mut last = self.last_state;
        let q = self.continued(&self.q, &mut last, self.last_t.unwrap_or(ts), ts);
        let state = self.wrist_state(ts, &q);
        let formation = Formation {
            queue,
            state: &state,
            moving: state.velocity.norm() > MOVING_SPEED
                || state.acceleration.norm() > MOVING_ACCELERATION,
            program,
            ts,
        };
        Some(formation.feasible(strokes))
    }
}

/// Which kind of orientation goal (the task's null space differs by kind).
fn orientation_kind(goal: &OrientationGoal) -> u8 {
    match goal {
        OrientationGoal::Free => 0,
        OrientationGoal::Frame(_) => 1,
        OrientationGoal::Direction { .. } => 2,
    }
}

pub(super) fn joint_posture(path: &JointPath<9>, blend: Option<&Blend>, t: f64) -> ArmQ<9> {
    let q = path.at(t);
    match blend {
        Some(b) if b.duration > 0.0 && t < b.t0 + b.duration => {
            let tau = (t - b.t0).max(0.0);
            let w = smoothstep5(tau / b.duration);
            let extrapolated = b.q + b.v * tau + b.a * (0.5 * tau * tau);
            let mut out = extrapolated * (1.0 - w) + q * w;
            // Stay inside the limits the path itself respects.
            for k in 0..9 {
                out[k] = out[k].clamp(path.lower_limit(k), path.upper_limit(k));
            }
            out
        }
        _ => q,
    }
}
