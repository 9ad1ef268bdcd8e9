//! `gestus realize INPUT`: a BML 1.0 document (or a MURML utterance) becomes
//! an animation (BVH, glTF, JSON), the speech audio (WAV) and BML feedback.
//! The work is `gestus_pipeline::Pipeline`'s; this command reads the
//! arguments and input files and writes the outputs.

pub(crate) mod speech;

use std::path::PathBuf;

use gestus_avatar::Avatar;
use gestus_export::glb::notes::{NoteStroke, NoteWarning, ViewerNotes};
use gestus_gestuary::Lexicon;
use gestus_pipeline::{
    choose_provider, AudioWanted, Pipeline, Problem, Realization, Refusal, Streamed,
};
use gestus_planner::bml::SyncName;
use gestus_planner::limits::{Cap, Limits};
use gestus_planner::planning::Scene;
use gestus_planner::Warning;
use gestus_speech::ProviderChoice;

use crate::clip_outputs::ClipOutputs;
use crate::commands::body::load_body;
use crate::failure::Failure;
use crate::output::{check_distinct, commit, stage, Content, Rendered, Staged};

#[derive(clap::Args)]
pub struct Args {
    /// A BML 1.0 document (one or more <bml> blocks) or a MURML utterance (`-`: standard input).
    input: PathBuf,
    /// Output; the extension picks the format: .bvh, .glb, .vrma, .json (animation) or .wav (the speech audio, same time zero). Repeat for several.
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    outputs: Vec<PathBuf>,
    /// Frames per second of the animation.
    #[arg(long, default_value_t = gestus_clip::DEFAULT_FPS)]
    fps: f64,
    /// Longest timeline, seconds: a text whose behaviours end later is refused (frames per render are capped at this times 240).
    #[arg(long, value_name = "SECONDS", default_value_t = gestus_planner::limits::MAX_DURATION)]
    max_duration: f64,
    /// Write BML 1.0 feedback (prediction and warnings) to this file (`-`: standard output).
    #[arg(long, value_name = "FB.xml")]
    feedback: Option<PathBuf>,
    /// A body file (TOML) that changes height, segments or limits.
    #[arg(long, value_name = "FILE", conflicts_with = "avatar")]
    body: Option<PathBuf>,
    /// Your own character (a VRM 1.0 / 0.x model, or a glTF binary with Mixamo or H-Anim bone names): the motion is solved at its proportions and every .glb output is that model with the animation added.
    #[arg(long, value_name = "MODEL.vrm|MODEL.glb")]
    avatar: Option<PathBuf>,
    /// A MURML lexicon searched before the built-in one. Repeat for several (searched in order).
    #[arg(long = "lexicon", value_name = "FILE")]
    lexicons: Vec<PathBuf>,
    /// A scene file (TOML or JSON) naming the points gaze and pointing targets refer to.
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// What times the speech: auto (eSpeak NG if it loads, else the estimator), espeak (eSpeak NG or an error), estimator.
    #[arg(long, value_name = "PROVIDER", default_value = "auto", value_parser = speech::parse_choice)]
    speech: ProviderChoice,
    /// Voice of every <speech> without gestus:voice (an eSpeak NG voice: en-us, en+f3, de ...).
    #[arg(long, value_name = "NAME")]
    voice: Option<String>,
    /// Language of every <speech> without xml:lang (BCP 47: en, en-GB, de ...).
    #[arg(long, value_name = "TAG")]
    language: Option<String>,
    /// Speaking rate of every <speech> without gestus:rate: words per minute (80-450) or a percentage of 175 (120%).
    #[arg(long, value_name = "RATE")]
    rate: Option<String>,
    /// Seed of the slight variation of repeated gestures (amplitude, direction, timing within a few percent): the same input and seed give the same output.
    #[arg(long, value_name = "N", default_value_t = 0)]
    seed: u64,
}

/// The output paths by kind.
struct Outputs {
    /// Animation files (.bvh, .glb, .json).
    clips: Vec<PathBuf>,
    /// Speech audio (.wav).
    wavs: Vec<PathBuf>,
}

impl Outputs {
    /// Sorts the paths by extension; an unknown one is bad input.
    fn classify(paths: &[PathBuf]) -> Result<Outputs, Failure> {
        let mut out = Outputs {
            clips: Vec::new(),
            wavs: Vec::new(),
        };
        for path in paths {
            let wav = path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("wav"));
            if wav {
                out.wavs.push(path.clone());
            } else if gestus_export::Format::from_path(path).is_some() {
                out.clips.push(path.clone());
            } else {
                return Err(Failure::BadInput(format!(
                    "{}: unknown output format; expected a file name ending in .bvh, .glb, .vrma, .json or .wav",
                    path.display()
                )));
            }
        }
        Ok(out)
    }

    fn any(&self) -> bool {
        !self.clips.is_empty() || !self.wavs.is_empty()
    }
}

fn print_warning(w: &Warning) {
    eprintln!("warning: {} [{}] {}", w.kind, w.id, w.located_message());
}

pub fn run(args: Args) -> Result<(), Failure> {
    crate::input::check_fps(args.fps)?;
    if !(args.max_duration.is_finite() && args.max_duration > 0.0) {
        return Err(Failure::BadInput(format!(
            "--max-duration {}: expected a positive number of seconds",
            args.max_duration
        )));
    }
    // Refuse unknown output formats and bad voice options before anything is written.
    let outputs = Outputs::classify(&args.outputs)?;
    check_distinct(
        args.outputs
            .iter()
            .chain(args.feedback.iter())
            .map(PathBuf::as_path),
    )?;
    let voice = speech::voice_options(
        args.voice.as_deref(),
        args.language.as_deref(),
        args.rate.as_deref(),
    )?;
    let avatar = match &args.avatar {
        Some(path) => Some(Avatar::from_file(path).map_err(|e| Failure::BadInput(e.to_string()))?),
        None => None,
    };
    let body = match &avatar {
        Some(a) => a.body(),
        None => load_body(args.body.as_ref())?,
    };
    let name = args.input.display().to_string();
    let text = crate::input::read_text(&args.input)?;
    let mut lexicons = Vec::new();
    for path in &args.lexicons {
        let parsed = Lexicon::from_file(path).map_err(|e| Failure::BadInput(e.to_string()))?;
        for w in &parsed.warnings {
            eprintln!("warning: {w}");
        }
        lexicons.push(parsed.value);
    }
    let scene = match &args.scene {
        Some(p) => Scene::from_file(p).map_err(|e| Failure::BadInput(e.to_string()))?,
        None => Scene::builtin(),
    };
    let chosen = choose_provider(args.speech, &voice).map_err(|p| speech::choice_failure(&p))?;
    for problem in &chosen.fallbacks {
        eprintln!("{}", speech::fallback_warning(problem));
    }
    let mut pipeline = Pipeline::new(&body, chosen.provider.as_ref())
        .with_lexicons(&lexicons)
        .with_scene(scene);
    pipeline.planner.voice = voice;
    pipeline.planner.seed = args.seed;
    pipeline.fps = args.fps;
    pipeline.limits = Limits::with_max_duration(args.max_duration);
    // Only outputs need the motor stage; only a WAV needs the audio.
    pipeline.motion = outputs.any();
    pipeline.audio = if outputs.wavs.is_empty() {
        AudioWanted::None
    } else {
        AudioWanted::Required
    };
    pipeline.strict_speech = args.speech == ProviderChoice::Espeak;
    // The animation files are written as the frames are rendered, into
    // staging files that are put in place only when every output is done.
    let mut clips = ClipOutputs::open(&outputs.clips, avatar.as_ref())?;
    let streamed = pipeline
        .realize_into(&name, &text, &mut clips)
        .map_err(|refusal| {
            for w in &refusal.warnings {
                print_warning(w);
            }
            refusal_failure(refusal, &outputs)
        })?;
    let realized = &streamed.realization;
    for w in &realized.warnings {
        print_warning(w);
    }
    eprintln!("{}", realized.describe());
    if let Some(line) = realized.speech_summary() {
        eprintln!("{line}");
    }
    let staged = clips.finish(Some(&viewer_notes(realized)))?;
    write_outputs(&streamed, staged, &outputs, args.feedback.as_ref())
}

/// What the viewer shows with a clip (kept in the `.glb`'s
/// `extras.gestus`): the warnings and every gesture's stroke.
fn viewer_notes(realized: &Realization) -> ViewerNotes {
    let warnings = realized
        .warnings
        .iter()
        .map(|w| NoteWarning {
            kind: w.kind.to_string(),
            id: w.id.clone(),
            description: w.located_message(),
        })
        .collect();
    let strokes = realized
        .prediction()
        .iter()
        // Gestures only: speech, gaze and head movements have no stroke to show.
        .filter(|b| {
            !matches!(
                b.element.as_str(),
                "speech"
                    | "gaze"
                    | "gazeShift"
                    | "head"
                    | "headDirectionShift"
                    | "posture"
                    | "postureShift"
                    | "face"
                    | "faceLexeme"
                    | "locomotion"
            )
        })
        .map(|b| NoteStroke {
            id: b.id.clone(),
            start: b.time(SyncName::StrokeStart),
            end: b.time(SyncName::StrokeEnd),
        })
        .filter(|s| s.start.is_finite() && s.end.is_finite() && s.end > s.start)
        .collect();
    ViewerNotes { warnings, strokes }
}

/// Why the pipeline stopped, in terms of the command line.
fn refusal_failure(refusal: Refusal, outputs: &Outputs) -> Failure {
    let wav = outputs
        .wavs
        .first()
        .map_or_else(String::new, |p| p.display().to_string());
    let problem = refusal.problem;
    let message = match &problem {
        Problem::NotSpokenBy { .. } => {
            format!("--speech espeak: {problem} (see the warnings above)")
        }
        Problem::Soundless { .. } => format!(
            "{wav}: no audio to write: {problem} \
             (install the Debian package espeak-ng and use --speech auto or espeak)"
        ),
        Problem::NoAudio(_) => format!("{wav}: {problem} (see the warnings above)"),
        Problem::Audio(_) => format!("{wav}: {problem}"),
        Problem::Limit(e) if matches!(e.cap, Cap::Duration | Cap::Frames) => {
            format!("{problem} (--max-duration raises it)")
        }
        Problem::Unreadable(_)
        | Problem::Motor { .. }
        | Problem::Limit(_)
        | Problem::Unanimatable { .. }
        | Problem::Output(_) => problem.to_string(),
    };
    if problem.is_input_error() {
        Failure::BadInput(message)
    } else {
        Failure::Environment(message)
    }
}

/// Puts every output in place (the animation files already written and
/// staged, then the feedback and the WAV); if anything fails, no regular
/// file is replaced.
fn write_outputs(
    streamed: &Streamed,
    mut staged: Vec<Staged>,
    outputs: &Outputs,
    feedback: Option<&PathBuf>,
) -> Result<(), Failure> {
    let realized = &streamed.realization;
    let mut files = Vec::new();
    let mut notes = Vec::new();
    if let Some(path) = feedback {
        files.push(Rendered {
            path: path.clone(),
            content: Content::Bytes(realized.feedback.clone().into_bytes()),
        });
        notes.push(format!("wrote {}", path.display()));
    }
    if let Some(rendered) = &streamed.rendered {
        for path in &outputs.clips {
            notes.push(format!(
                "wrote {} ({} frames at {} fps, {:.2} s)",
                path.display(),
                rendered.frames,
                rendered.fps,
                rendered.duration()
            ));
        }
        if let Some(first) = outputs.wavs.first() {
            let wav = realized
                .wav()
                .ok_or_else(|| {
                    Failure::Environment(format!("{}: no audio was made", first.display()))
                })?
                .map_err(|e| Failure::Environment(format!("{}: {e}", first.display())))?;
            for path in &outputs.wavs {
                notes.push(format!(
                    "wrote {} ({:.2} s of speech audio from the clip's time zero, {} bytes)",
                    path.display(),
                    rendered.duration(),
                    wav.len()
                ));
                files.push(Rendered {
                    path: path.clone(),
                    content: Content::Bytes(wav.clone()),
                });
            }
        }
    }
    staged.extend(stage(&files)?);
    commit(staged)?;
    for note in notes {
        eprintln!("{note}");
    }
    Ok(())
}
