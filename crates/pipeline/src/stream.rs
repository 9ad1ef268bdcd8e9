//! Realizing into a sink frame by frame: the motor stage's performer
//! renders one frame at a time, and each frame goes to a [`FrameSink`] as
//! soon as it is made (a file writer, say) instead of into a [`Clip`], so
//! the memory a realization needs does not grow with the clip's length.
//! [`Pipeline::realize`] is this with a sink that collects the clip.

use gestus_body::Pose;
use gestus_clip::{check_frame, Clip, ClipHead, SpeechTrack};
use gestus_motor::{AnimationQueue, MotorError, MotorWarning};

use crate::realize::{Pipeline, Realization};
use crate::refusal::Refusal;

/// Where rendered frames go, in order.
pub trait FrameSink {
    /// Before the first frame: the body, frame rate, number of frames and
    /// the speech track of the clip to come. Called at most once, and not
    /// at all when the text is refused before rendering or motion is off.
    fn begin(&mut self, head: &ClipHead<'_>) -> Result<(), String>;
    /// The next frame (frame `i` is at `i / fps` seconds). An error stops
    /// the realization: it is refused with [`crate::Problem::Output`].
    fn frame(&mut self, pose: &Pose) -> Result<(), String>;
}

/// A sink that keeps every frame: the clip of [`Pipeline::realize`].
#[derive(Debug, Default)]
pub struct ClipCollector {
    clip: Option<Clip>,
}

impl ClipCollector {
    /// The clip, with its speech track; `None` when nothing was rendered.
    pub fn into_clip(self) -> Option<Clip> {
        self.clip
    }
}

impl FrameSink for ClipCollector {
    fn begin(&mut self, head: &ClipHead<'_>) -> Result<(), String> {
        let mut clip = Clip::new(head.body.clone(), head.fps).map_err(|e| e.to_string())?;
        clip.frames.reserve(head.frames);
        clip.speech = head.speech.cloned();
        self.clip = Some(clip);
        Ok(())
    }

    fn frame(&mut self, pose: &Pose) -> Result<(), String> {
        match &mut self.clip {
            // The frames are checked as they are rendered.
            Some(clip) => clip.frames.push(pose.clone()),
            None => return Err("a frame came before the clip began".into()),
        }
        Ok(())
    }
}

/// How much was rendered into a sink.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rendered {
    pub frames: usize,
    pub fps: f64,
}

impl Rendered {
    /// Time of the last frame, seconds (as [`Clip::duration`]).
    pub fn duration(&self) -> f64 {
        self.frames.saturating_sub(1) as f64 / self.fps
    }
}

/// A realization whose frames went to a sink.
#[derive(Debug, Clone)]
pub struct Streamed {
    /// Everything but the clip (`realization.clip` is `None`).
    pub realization: Realization,
    /// What the sink received; `None` when motion was off.
    pub rendered: Option<Rendered>,
}

/// Why rendering into a sink stopped.
pub(crate) enum RenderFailure {
    Motor(MotorError),
    Sink(String),
}

/// Renders `queue` at `fps` for at least `until` seconds into `sink`, frame
/// by frame: the frames [`AnimationQueue::render`] makes, checked as it
/// checks them, with the warnings of the run.
pub(crate) fn render_into(
    queue: &AnimationQueue,
    fps: f64,
    until: f64,
    speech: Option<&SpeechTrack>,
    sink: &mut dyn FrameSink,
) -> Result<(Rendered, Vec<MotorWarning>), RenderFailure> {
    let frames = queue
        .frame_count(fps, until)
        .map_err(RenderFailure::Motor)?;
    let body = queue.body();
    let head = ClipHead {
        body,
        fps,
        frames,
        speech,
    };
    sink.begin(&head).map_err(RenderFailure::Sink)?;
    let mut performer = queue.performer();
    for i in 0..frames {
        let pose = performer.sample(i as f64 / fps);
        check_frame(body, i, pose)
            .map_err(|e| RenderFailure::Motor(MotorError::Plan(format!("frame {i}: {e}"))))?;
        sink.frame(pose).map_err(RenderFailure::Sink)?;
    }
    Ok((Rendered { frames, fps }, performer.finish()))
}

impl Pipeline<'_> {
    /// Realizes `text` as [`Pipeline::realize`] does, each frame going to
    /// `sink` as it is rendered instead of into a clip. The feedback and
    /// warnings include the motor stage's, so they come after the last
    /// frame: a caller writing files keeps them all temporary until then.
    pub fn realize_into(
        &self,
        name: &str,
        text: &str,
        sink: &mut dyn FrameSink,
    ) -> Result<Streamed, Refusal> {
        let (realization, rendered) = self.realize_with(name, text, sink)?;
        Ok(Streamed {
            realization,
            rendered,
        })
    }
}
