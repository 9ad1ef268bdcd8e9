//! How long each phase of a behaviour may and wants to take: the durations
//! the body can achieve.
//!
//! Every behaviour is a chain of sync points start ≤ ready ≤ strokeStart ≤
//! stroke ≤ strokeEnd ≤ relax ≤ end (plus speech `<sync>` points and the
//! strokes of repeated head movements). Between consecutive points lies a
//! phase with a minimum and a preferred duration; some points are tied
//! rigidly (speech words come when the speech provider says).

use crate::bml::{HeadLexeme, HeadSpec, Influence, SyncName};

/// Fitts-type movement time of a hand movement of amplitude `a` metres:
/// T = 0.24 s · ln(1 + 100 · A/m), the Shannon form of Fitts' law
/// (MacKenzie 1992, T = b · ln(1 + A/W)) with b = 0.24 s and target width
/// W = 1 cm, as the project's scheduling model prescribes.
pub fn fitts_time(amplitude: f64) -> f64 {
    0.24 * (1.0 + 100.0 * amplitude.max(0.0)).ln()
}

/// Shortest preparation of an arm gesture, seconds: the hand takes its
/// shape and orientation in it, which the motor stage does in its
/// stereotyped transition of 0.4 s (the reference engine's, MURML.md), also
/// when the wrist hardly moves (a gesture that flows into the next at the
/// same place).
pub const HAND_FORMING: f64 = 0.4;

/// A point of a behaviour's chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Point {
    Sync(SyncName),
    /// The i-th speech `<sync>` point.
    Text(usize),
    /// The stroke of repetition i + 2 (`beh:stroke:2` is `Repeat(0)`).
    Repeat(usize),
}

/// Which preferences are met first when not all can be: strokes, then
/// preparations, then retractions, then holds (which absorb what is left, as
/// Kita's pre- and post-stroke holds do).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Tier {
    Stroke,
    Preparation,
    Retraction,
    Hold,
}

/// The minimum and the preferred duration of something, seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Durations {
    pub min: f64,
    pub pref: f64,
}

impl Durations {
    pub const ZERO: Durations = Durations {
        min: 0.0,
        pref: 0.0,
    };

    pub fn new(min: f64, pref: f64) -> Self {
        Self {
            min,
            pref: pref.max(min),
        }
    }

    pub fn exactly(d: f64) -> Self {
        Self { min: d, pref: d }
    }

    fn scaled(self, f: f64) -> Self {
        Self {
            min: self.min * f,
            pref: self.pref * f,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    pub from: Point,
    pub to: Point,
    pub durations: Durations,
    pub tier: Tier,
    /// What the phase is, for messages ("preparation", "stroke" …).
    pub what: &'static str,
}

/// How a behaviour adapts when its preferred durations do not fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stretch {
    /// Movement phases keep their preferred durations as far as possible; the
    /// holds take up the rest (gestures, gaze, wait).
    Holds,
    /// All phases scale together (head movements, gaze and posture shifts).
    Proportional,
    /// Nothing moves relative to the start (speech).
    Rigid,
}

/// The timing of one behaviour.
#[derive(Debug, Clone, PartialEq)]
pub struct BehaviourModel {
    pub phases: Vec<Phase>,
    /// `x_to - x_from = value`.
    pub fixed: Vec<(Point, Point, f64)>,
    pub stretch: Stretch,
    /// Ids of the speech `<sync>` points (`Point::Text(i)`).
    pub text_syncs: Vec<String>,
    /// Number of `Point::Repeat` points.
    pub repeats: usize,
}

use Point::Sync as S;
use SyncName::*;

fn phase(from: Point, to: Point, durations: Durations, tier: Tier, what: &'static str) -> Phase {
    Phase {
        from,
        to,
        durations,
        tier,
        what,
    }
}

fn tie(model: &mut BehaviourModel, points: &[SyncName]) {
    for w in points.windows(2) {
        model.fixed.push((S(w[0]), S(w[1]), 0.0));
    }
}

impl BehaviourModel {
    fn empty(stretch: Stretch) -> Self {
        Self {
            phases: Vec::new(),
            fixed: Vec::new(),
            stretch,
            text_syncs: Vec::new(),
            repeats: 0,
        }
    }

    /// A gesture or pointing: preparation, optional pre-stroke hold, stroke
    /// (split at the stroke instant), optional post-stroke hold, retraction
    /// (Kendon 1980; Kita, van Gijn & van der Hulst 1998).
    pub fn arm(
        preparation: Durations,
        stroke: Durations,
        stroke_peak: f64,
        retraction: Durations,
    ) -> Self {
        let f = stroke_peak.clamp(0.0, 1.0);
        let mut m = Self::empty(Stretch::Holds);
        m.phases = vec![
            phase(
                S(Start),
                S(Ready),
                preparation,
                Tier::Preparation,
                "preparation",
            ),
            phase(
                S(Ready),
                S(StrokeStart),
                Durations::ZERO,
                Tier::Hold,
                "pre-stroke hold",
            ),
            phase(
                S(StrokeStart),
                S(Stroke),
                stroke.scaled(f),
                Tier::Stroke,
                "stroke",
            ),
            phase(
                S(Stroke),
                S(StrokeEnd),
                stroke.scaled(1.0 - f),
                Tier::Stroke,
                "stroke",
            ),
            phase(
                S(StrokeEnd),
                S(Relax),
                Durations::ZERO,
                Tier::Hold,
                "post-stroke hold",
            ),
            phase(S(Relax), S(End), retraction, Tier::Retraction, "retraction"),
        ];
        m
    }

    /// A speech: every point at the time the speech provider gives, relative
    /// to its start. start = ready = strokeStart = stroke; strokeEnd = relax = end.
    pub fn speech(duration: f64, syncs: impl IntoIterator<Item = (String, f64)>) -> Self {
        let mut m = Self::empty(Stretch::Rigid);
        tie(&mut m, &[Start, Ready, StrokeStart, Stroke]);
        tie(&mut m, &[StrokeEnd, Relax, End]);
        m.fixed.push((S(Start), S(End), duration));
        for (i, (id, t)) in syncs.into_iter().enumerate() {
            m.fixed.push((S(Start), Point::Text(i), t));
            m.text_syncs.push(id);
        }
        m
    }

    /// A head nod, shake or tilt: a short onset, `repetition` cycles (the
    /// k-th stroke at the extreme of cycle k), a short return. Durations do
    /// not depend on `amount` (isochrony: larger movements are faster, not
    /// longer; the paper, §4.1).
    pub fn head(spec: &HeadSpec) -> Self {
        let cycle = match spec.known.unwrap_or(HeadLexeme::Nod) {
            HeadLexeme::Nod => Durations::new(HEAD_NOD_CYCLE_MIN, HEAD_NOD_CYCLE),
            HeadLexeme::Shake => Durations::new(HEAD_SHAKE_CYCLE_MIN, HEAD_SHAKE_CYCLE),
            HeadLexeme::Tilt => Durations::new(HEAD_TILT_CYCLE_MIN, HEAD_TILT_CYCLE),
        };
        let reps = spec.repetition.max(1) as usize;
        let mut m = Self::empty(Stretch::Proportional);
        m.repeats = reps - 1;
        m.phases.push(phase(
            S(Start),
            S(Ready),
            Durations::new(HEAD_ONSET_MIN, HEAD_ONSET),
            Tier::Preparation,
            "onset",
        ));
        m.phases.push(phase(
            S(Ready),
            S(StrokeStart),
            Durations::ZERO,
            Tier::Hold,
            "hold",
        ));
        m.phases.push(phase(
            S(StrokeStart),
            S(Stroke),
            cycle.scaled(0.5),
            Tier::Stroke,
            "stroke",
        ));
        let mut last = S(Stroke);
        for i in 0..reps - 1 {
            m.phases
                .push(phase(last, Point::Repeat(i), cycle, Tier::Stroke, "stroke"));
            last = Point::Repeat(i);
        }
        m.phases.push(phase(
            last,
            S(StrokeEnd),
            cycle.scaled(0.5),
            Tier::Stroke,
            "stroke",
        ));
        m.phases.push(phase(
            S(StrokeEnd),
            S(Relax),
            Durations::ZERO,
            Tier::Hold,
            "hold",
        ));
        m.phases.push(phase(
            S(Relax),
            S(End),
            Durations::new(HEAD_RETURN_MIN, HEAD_RETURN),
            Tier::Retraction,
            "return",
        ));
        m
    }

    /// `gaze`: shift to the target (start → ready), hold (stroke → strokeEnd),
    /// shift back (relax → end). ready = strokeStart = stroke; strokeEnd = relax.
    pub fn gaze(influence: Influence) -> Self {
        let shift = gaze_shift_durations(influence);
        let mut m = Self::empty(Stretch::Holds);
        tie(&mut m, &[Ready, StrokeStart, Stroke]);
        tie(&mut m, &[StrokeEnd, Relax]);
        m.phases.push(phase(
            S(Start),
            S(Ready),
            shift,
            Tier::Preparation,
            "gaze shift",
        ));
        m.phases.push(phase(
            S(Stroke),
            S(StrokeEnd),
            Durations::new(0.0, GAZE_HOLD),
            Tier::Hold,
            "gaze hold",
        ));
        m.phases.push(phase(
            S(Relax),
            S(End),
            shift,
            Tier::Retraction,
            "gaze return",
        ));
        m
    }

    /// `gazeShift`: a lasting change of gaze, start → ready; every later
    /// point equals ready.
    pub fn gaze_shift(influence: Influence) -> Self {
        let mut m = Self::empty(Stretch::Proportional);
        tie(&mut m, &[Ready, StrokeStart, Stroke, StrokeEnd, Relax, End]);
        m.phases.push(phase(
            S(Start),
            S(Ready),
            gaze_shift_durations(influence),
            Tier::Preparation,
            "gaze shift",
        ));
        m
    }

    /// `postureShift`: one transition, start → ready; every later point equals ready.
    pub fn posture_shift() -> Self {
        let mut m = Self::empty(Stretch::Proportional);
        tie(&mut m, &[Ready, StrokeStart, Stroke, StrokeEnd, Relax, End]);
        m.phases.push(phase(
            S(Start),
            S(Ready),
            Durations::new(POSTURE_SHIFT_MIN, POSTURE_SHIFT),
            Tier::Preparation,
            "posture shift",
        ));
        m
    }

    /// `wait` (and unsupported placeholders): start = ready = strokeStart =
    /// stroke, strokeEnd = relax = end, any duration (preferably none).
    pub fn wait() -> Self {
        let mut m = Self::empty(Stretch::Holds);
        tie(&mut m, &[Start, Ready, StrokeStart, Stroke]);
        tie(&mut m, &[StrokeEnd, Relax, End]);
        m.phases.push(phase(
            S(Stroke),
            S(StrokeEnd),
            Durations::ZERO,
            Tier::Hold,
            "wait",
        ));
        m
    }

    /// Where `p` stands among the behaviour's points: the seven sync
    /// points, then the speech `<sync>` points, then the repeated strokes.
    pub fn point_index(&self, p: Point) -> usize {
        match p {
            Point::Sync(s) => s.index(),
            Point::Text(i) => 7 + i,
            Point::Repeat(i) => 7 + self.text_syncs.len() + i,
        }
    }

    /// For each point (in [`Self::point_index`] order), whether the model
    /// alone keeps it at or after the start: a chain of phases and fixed
    /// differences of no negative length leads to it from the start. Such a
    /// point needs no constraint of its own to stay within the block.
    pub fn after_start(&self) -> Vec<bool> {
        let count = 7 + self.text_syncs.len() + self.repeats;
        let mut after = vec![false; count];
        after[SyncName::Start.index()] = true;
        // Each difference of no negative length, as (from, to).
        let steps = || {
            self.phases
                .iter()
                .map(|p| (p.from, p.to, p.durations.min))
                .chain(
                    self.fixed
                        .iter()
                        .flat_map(|&(a, b, v)| [(a, b, v), (b, a, -v)]),
                )
                .filter(|&(_, _, w)| w >= 0.0)
                .map(|(a, b, _)| (self.point_index(a), self.point_index(b)))
        };
        // Models are chains: a pass or two settles them; each pass that
        // changes something marks at least one more point.
        let mut changed = true;
        while changed {
            changed = false;
            for (a, b) in steps() {
                if after[a] && !after[b] {
                    after[b] = true;
                    changed = true;
                }
            }
        }
        after
    }

    /// The smallest start-to-end duration.
    pub fn min_duration(&self) -> f64 {
        match self
            .fixed
            .iter()
            .find(|(a, b, _)| *a == S(Start) && *b == S(End))
        {
            Some((_, _, d)) => *d,
            None => self.phases.iter().map(|p| p.durations.min).sum(),
        }
    }
}

fn gaze_shift_durations(influence: Influence) -> Durations {
    match influence {
        Influence::Eyes => Durations::new(GAZE_EYES_MIN, GAZE_EYES),
        Influence::Neck => Durations::new(GAZE_NECK_MIN, GAZE_NECK),
        Influence::Shoulder => Durations::new(GAZE_SHOULDER_MIN, GAZE_SHOULDER),
        Influence::Waist | Influence::Whole => Durations::new(GAZE_WAIST_MIN, GAZE_WAIST),
    }
}

// Model constants (seconds); docs/bml.md lists them with their reasons.
/// One nod cycle (down and up).
pub const HEAD_NOD_CYCLE: f64 = 0.5;
pub const HEAD_NOD_CYCLE_MIN: f64 = 0.25;
/// One shake cycle (to one side, the other, back).
pub const HEAD_SHAKE_CYCLE: f64 = 0.6;
pub const HEAD_SHAKE_CYCLE_MIN: f64 = 0.3;
/// Tilt and return.
pub const HEAD_TILT_CYCLE: f64 = 0.8;
pub const HEAD_TILT_CYCLE_MIN: f64 = 0.4;
pub const HEAD_ONSET: f64 = 0.1;
pub const HEAD_ONSET_MIN: f64 = 0.05;
pub const HEAD_RETURN: f64 = 0.15;
pub const HEAD_RETURN_MIN: f64 = 0.05;
/// A saccade of the eyes alone; about 20° by the main sequence, 2.2 ms/° +
/// 21 ms (Carpenter 1988) gives 65 ms, rounded up for the eyelids.
pub const GAZE_EYES: f64 = 0.1;
pub const GAZE_EYES_MIN: f64 = 0.05;
/// Eyes and head together.
pub const GAZE_NECK: f64 = 0.4;
pub const GAZE_NECK_MIN: f64 = 0.2;
pub const GAZE_SHOULDER: f64 = 0.6;
pub const GAZE_SHOULDER_MIN: f64 = 0.3;
pub const GAZE_WAIST: f64 = 0.8;
pub const GAZE_WAIST_MIN: f64 = 0.4;
/// How long a `gaze` rests on its target when nothing says otherwise.
pub const GAZE_HOLD: f64 = 1.0;
pub const POSTURE_SHIFT: f64 = 1.5;
pub const POSTURE_SHIFT_MIN: f64 = 0.8;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fitts_law_values() {
        assert_eq!(fitts_time(0.0), 0.0);
        // 0.24 ln(31) for 30 cm.
        assert!(
            (fitts_time(0.30) - 0.824_157).abs() < 1e-6,
            "{}",
            fitts_time(0.3)
        );
        assert!((fitts_time(0.10) - 0.24 * 11f64.ln()).abs() < 1e-12);
        assert_eq!(fitts_time(-1.0), 0.0);
    }

    #[test]
    fn head_chain_has_one_point_per_extra_repetition() {
        let spec = HeadSpec {
            lexeme: "NOD".into(),
            known: Some(HeadLexeme::Nod),
            repetition: 3,
            amount: 0.5,
        };
        let m = BehaviourModel::head(&spec);
        assert_eq!(m.repeats, 2);
        // onset 0.05 + 3 cycles of 0.25 + return 0.05.
        assert!((m.min_duration() - (0.05 + 0.75 + 0.05)).abs() < 1e-12);
        let pref: f64 = m.phases.iter().map(|p| p.durations.pref).sum();
        assert!((pref - (0.1 + 1.5 + 0.15)).abs() < 1e-12);
    }

    #[test]
    fn points_the_model_keeps_after_the_start() {
        let spec = HeadSpec {
            lexeme: "NOD".into(),
            known: Some(HeadLexeme::Nod),
            repetition: 3,
            amount: 0.5,
        };
        // A head movement: every point follows the start through its phases.
        assert_eq!(BehaviourModel::head(&spec).after_start(), [true; 9]);
        // A sync point a provider put before the speech's start is not kept
        // after it by the model (it needs its own bound).
        let m = BehaviourModel::speech(1.5, [("a".into(), 0.4), ("b".into(), -0.1)]);
        assert_eq!(
            m.after_start(),
            [true, true, true, true, true, true, true, true, false]
        );
    }

    #[test]
    fn speech_is_rigid() {
        let m = BehaviourModel::speech(1.5, [("s1".into(), 0.4)]);
        assert_eq!(m.min_duration(), 1.5);
        assert!(m.fixed.contains(&(S(Start), Point::Text(0), 0.4)));
        assert_eq!(m.stretch, Stretch::Rigid);
    }
}
