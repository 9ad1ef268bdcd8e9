//! Clips: the DOF values of a body sampled at a fixed frame rate.
//!
//! A clip is what the animation queue renders and what the exporters write.
//! Frame `i` is at time `i / fps` seconds from the clip's start. World
//! positions of any joint are computed on demand by forward kinematics.

use gestus_body::{Body, EndPoint, JointFrames, JointId, Pose};
use nalgebra::Vector3;

/// The default frame rate, frames per second.
pub const DEFAULT_FPS: f64 = 60.0;

/// Why a clip could not be made or extended.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClipError {
    #[error("frame rate must be a positive finite number of frames per second, found {0}")]
    BadFrameRate(f64),
    #[error("frame {frame}: expected {expected} DOF values, found {found}")]
    WrongDofCount {
        frame: usize,
        expected: usize,
        found: usize,
    },
    #[error("frame {frame}: DOF `{dof}` is not a finite number")]
    NotFinite { frame: usize, dof: String },
}

/// A sampled animation of one body.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    pub body: Body,
    pub fps: f64,
    pub frames: Vec<Pose>,
    /// What is said along the clip (word and sync times on the clip's time
    /// axis), when the clip was realized from speech; `None` otherwise.
    pub speech: Option<SpeechTrack>,
}

/// The speech that goes with a clip: every speech behaviour that is spoken,
/// with its words and sync points. All times are seconds on the clip's own
/// time axis (frame `i` is at `i / fps`), so a recording of the speech that
/// starts at the clip's time zero lines up with it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SpeechTrack {
    /// In order of start time.
    pub speeches: Vec<SpeechSegment>,
}

/// One spoken `<speech>` (or other utterance) of a clip.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeechSegment {
    /// The behaviour's id (`block:behaviour` for BML).
    pub id: String,
    /// What timed it: `espeak-ng` (synthesized, with audio) or `estimator`.
    pub provider: String,
    /// When the speech starts and ends, seconds.
    pub start: f64,
    pub end: f64,
    /// Every word in spoken order.
    pub words: Vec<TimedWord>,
    /// The sync points of the speech text, in text order.
    pub syncs: Vec<TimedSync>,
}

/// A word and when its sound starts and ends, seconds on the clip's axis.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedWord {
    pub text: String,
    pub start: f64,
    pub end: f64,
}

/// A named point of a speech text (a BML `<sync id>`), seconds on the clip's axis.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedSync {
    pub id: String,
    pub time: f64,
}

impl SpeechTrack {
    /// When the last speech ends (0 without speech).
    pub fn end(&self) -> f64 {
        self.speeches.iter().map(|s| s.end).fold(0.0, f64::max)
    }

    /// Every time in the track is a finite number of seconds ≥ 0, and each
    /// span and word runs forwards.
    pub fn check(&self) -> Result<(), String> {
        let time = |what: String, t: f64| {
            if t.is_finite() && t >= 0.0 {
                Ok(())
            } else {
                Err(format!("{what} is {t}, not a time ≥ 0"))
            }
        };
        for s in &self.speeches {
            time(format!("the start of speech `{}`", s.id), s.start)?;
            time(format!("the end of speech `{}`", s.id), s.end)?;
            if s.end < s.start {
                return Err(format!("speech `{}` ends before it starts", s.id));
            }
            for w in &s.words {
                time(
                    format!("the start of word `{}` of `{}`", w.text, s.id),
                    w.start,
                )?;
                time(format!("the end of word `{}` of `{}`", w.text, s.id), w.end)?;
                if w.end < w.start {
                    return Err(format!(
                        "word `{}` of `{}` ends before it starts",
                        w.text, s.id
                    ));
                }
            }
            for y in &s.syncs {
                time(format!("sync `{}` of `{}`", y.id, s.id), y.time)?;
            }
        }
        Ok(())
    }
}

impl Clip {
    /// An empty clip at `fps` frames per second.
    pub fn new(body: Body, fps: f64) -> Result<Clip, ClipError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(ClipError::BadFrameRate(fps));
        }
        Ok(Clip {
            body,
            fps,
            frames: Vec::new(),
            speech: None,
        })
    }

    /// Appends a frame, checking that it fits the body and is finite.
    pub fn push(&mut self, pose: Pose) -> Result<(), ClipError> {
        check_frame(&self.body, self.frames.len(), &pose)?;
        self.frames.push(pose);
        Ok(())
    }

    pub fn len(&self) -> usize {
        self.frames.len()
    }

    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Time of frame `i`, seconds.
    pub fn time(&self, i: usize) -> f64 {
        i as f64 / self.fps
    }

    /// Time of the last frame, seconds (0 for fewer than two frames).
    pub fn duration(&self) -> f64 {
        self.frames.len().saturating_sub(1) as f64 / self.fps
    }

    /// World transforms of every joint at frame `i`.
    pub fn joint_frames(&self, i: usize) -> JointFrames {
        self.body.forward(&self.frames[i])
    }

    /// World positions of every joint at frame `i`.
    pub fn world_positions(&self, i: usize) -> Vec<Vector3<f64>> {
        self.joint_frames(i).position
    }

    /// World position of one point (a joint centre or end site) at every frame.
    pub fn point_track(&self, point: &EndPoint) -> Vec<Vector3<f64>> {
        let mut frames = self.body.forward(&self.body.zero_pose());
        self.frames
            .iter()
            .map(|pose| {
                self.body.forward_into(pose, &mut frames);
                self.body.point_position(&frames, point)
            })
            .collect()
    }

    /// World position of one joint centre at every frame.
    pub fn joint_track(&self, joint: JointId) -> Vec<Vector3<f64>> {
        self.point_track(&self.body.centre(joint))
    }
}

/// Whether `pose` can be frame `frame` of a clip of `body`: one value per
/// DOF, every value finite (what [`Clip::push`] checks).
pub fn check_frame(body: &Body, frame: usize, pose: &Pose) -> Result<(), ClipError> {
    if pose.q.len() != body.dofs.len() {
        return Err(ClipError::WrongDofCount {
            frame,
            expected: body.dofs.len(),
            found: pose.q.len(),
        });
    }
    if let Some(i) = pose.q.iter().position(|v| !v.is_finite()) {
        return Err(ClipError::NotFinite {
            frame,
            dof: body.dofs[i].name.clone(),
        });
    }
    if !pose.root_position.iter().all(|v| v.is_finite()) {
        return Err(ClipError::NotFinite {
            frame,
            dof: "root position".into(),
        });
    }
    Ok(())
}

/// What a file of a clip needs to know before its first frame, for
/// writing the frames as they are rendered instead of from a whole
/// [`Clip`]: the body, the frame rate, how many frames will come and the
/// speech along them.
#[derive(Debug, Clone, Copy)]
pub struct ClipHead<'a> {
    pub body: &'a Body,
    pub fps: f64,
    /// Frames that will follow, frame `i` at `i / fps` seconds.
    pub frames: usize,
    pub speech: Option<&'a SpeechTrack>,
}

impl<'a> ClipHead<'a> {
    /// The head of a whole clip.
    pub fn of(clip: &'a Clip) -> ClipHead<'a> {
        ClipHead {
            body: &clip.body,
            fps: clip.fps,
            frames: clip.frames.len(),
            speech: clip.speech.as_ref(),
        }
    }

    /// Time of the last frame, seconds (as [`Clip::duration`]).
    pub fn duration(&self) -> f64 {
        self.frames.saturating_sub(1) as f64 / self.fps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_checked_and_tracks_follow_forward_kinematics() {
        let body = Body::default();
        assert!(matches!(
            Clip::new(body.clone(), 0.0),
            Err(ClipError::BadFrameRate(_))
        ));
        assert!(Clip::new(body.clone(), f64::NAN).is_err());
        let mut clip = Clip::new(body.clone(), 120.0).unwrap();
        let elbow = body.dof_id("l_elbow_flexion").unwrap();
        for i in 0..=120 {
            let mut pose = body.zero_pose();
            pose.q[elbow] = std::f64::consts::FRAC_PI_2 * i as f64 / 120.0;
            clip.push(pose).unwrap();
        }
        assert_eq!(clip.len(), 121);
        assert!((clip.duration() - 1.0).abs() < 1e-12);
        let wrist = clip.joint_track(body.joint_id("l_wrist").unwrap());
        let elbow_pos = clip.world_positions(0)[body.joint_id("l_elbow").unwrap()];
        let forearm = body.proportions.forearm;
        // At 90° of flexion the wrist is one forearm in front of the elbow.
        assert!((wrist[120] - (elbow_pos + Vector3::new(0.0, 0.0, forearm))).norm() < 1e-9);
        let mut bad = body.zero_pose();
        bad.q[3] = f64::INFINITY;
        let err = clip.push(bad).unwrap_err().to_string();
        assert!(
            err.contains("frame 121") && err.contains("not a finite number"),
            "{err}"
        );
        let short = Pose {
            root_position: Vector3::zeros(),
            q: vec![0.0; 3],
        };
        assert!(matches!(
            clip.push(short),
            Err(ClipError::WrongDofCount { .. })
        ));
    }

    #[test]
    fn a_speech_track_is_checked_and_knows_its_end() {
        let word = |text: &str, start, end| TimedWord {
            text: text.into(),
            start,
            end,
        };
        let mut track = SpeechTrack {
            speeches: vec![SpeechSegment {
                id: "b:s".into(),
                provider: "estimator".into(),
                start: 0.5,
                end: 1.25,
                words: vec![word("Look", 0.5, 0.8), word("there", 0.8, 1.25)],
                syncs: vec![TimedSync {
                    id: "tm1".into(),
                    time: 0.8,
                }],
            }],
        };
        assert_eq!(track.check(), Ok(()));
        assert_eq!(track.end(), 1.25);
        assert_eq!(SpeechTrack::default().end(), 0.0);
        track.speeches[0].words[1].end = 0.7;
        assert_eq!(
            track.check(),
            Err("word `there` of `b:s` ends before it starts".into())
        );
        track.speeches[0].words[1].end = 1.25;
        track.speeches[0].syncs[0].time = f64::NAN;
        assert_eq!(
            track.check(),
            Err("sync `tm1` of `b:s` is NaN, not a time ≥ 0".into())
        );
        let clip = Clip::new(Body::default(), 30.0).unwrap();
        assert!(clip.speech.is_none());
    }
}
