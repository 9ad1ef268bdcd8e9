//! `gestus batch INPUTS... --out-dir DIR -o bvh,json`: many BML or MURML
//! files realized in parallel, each as `gestus realize` would, into
//! `DIR/<input stem>.<ext>`. A file that fails is reported and the others
//! are still done; the exit status is 0 only when every file succeeded.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use gestus_export::Format;
use gestus_pipeline::{choose_provider, AudioWanted, Pipeline};
use gestus_speech::ProviderChoice;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::clip_outputs::ClipOutputs;
use crate::commands::body::load_body;
use crate::commands::realize::speech;
use crate::failure::Failure;
use crate::output::{commit, stage, Content, Rendered};

#[derive(clap::Args)]
pub struct Args {
    /// BML 1.0 documents or MURML utterances.
    #[arg(required = true, value_name = "INPUT")]
    inputs: Vec<PathBuf>,
    /// Directory the outputs go to (made if missing), each named after its input: DIR/NAME.EXT.
    #[arg(long, value_name = "DIR")]
    out_dir: PathBuf,
    /// Output formats, comma-separated: bvh, glb, json, wav.
    #[arg(
        short = 'o',
        long = "output",
        value_name = "FORMATS",
        value_delimiter = ',',
        required = true
    )]
    formats: Vec<String>,
    /// Files realized at once (default: one per CPU).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Frames per second of the animations.
    #[arg(long, default_value_t = gestus_clip::DEFAULT_FPS)]
    fps: f64,
    /// A body file (TOML) that changes height, segments or limits.
    #[arg(long, value_name = "FILE")]
    body: Option<PathBuf>,
    /// What times the speech: auto (eSpeak NG if it loads, else the estimator), espeak, estimator.
    #[arg(long, value_name = "PROVIDER", default_value = "auto", value_parser = speech::parse_choice)]
    speech: ProviderChoice,
}

/// One output kind of the batch.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Clip(Format),
    Wav,
}

impl Kind {
    fn parse(name: &str) -> Result<Kind, Failure> {
        match name.trim().to_ascii_lowercase().as_str() {
            "bvh" => Ok(Kind::Clip(Format::Bvh)),
            "glb" => Ok(Kind::Clip(Format::Glb)),
            "json" => Ok(Kind::Clip(Format::Json)),
            "wav" => Ok(Kind::Wav),
            other => Err(Failure::BadInput(format!(
                "-o {other}: unknown output format; expected bvh, glb, json or wav"
            ))),
        }
    }

    fn extension(self) -> &'static str {
        match self {
            Kind::Clip(f) => f.extension(),
            Kind::Wav => "wav",
        }
    }
}

/// What one file became.
struct Done {
    frames: usize,
    warnings: usize,
}

/// Why one file failed, and whether the input was at fault.
struct Failed {
    message: String,
    bad_input: bool,
}

pub fn run(args: Args) -> Result<(), Failure> {
    if !(args.fps.is_finite() && args.fps > 0.0) {
        return Err(Failure::BadInput(format!(
            "--fps {}: expected a positive number of frames per second",
            args.fps
        )));
    }
    if args.jobs == Some(0) {
        return Err(Failure::BadInput(
            "--jobs 0: expected at least one job".into(),
        ));
    }
    let mut kinds: Vec<Kind> = Vec::new();
    for name in &args.formats {
        let kind = Kind::parse(name)?;
        if !kinds.contains(&kind) {
            kinds.push(kind);
        }
    }
    let stems = output_stems(&args.inputs)?;
    std::fs::create_dir_all(&args.out_dir).map_err(|e| {
        Failure::Environment(format!(
            "{}: cannot make the directory: {e}",
            args.out_dir.display()
        ))
    })?;
    let body = load_body(args.body.as_ref())?;
    let voice = gestus_speech::VoiceOptions::default();
    let chosen = choose_provider(args.speech, &voice).map_err(|p| speech::choice_failure(&p))?;
    for problem in &chosen.fallbacks {
        eprintln!("{}", speech::fallback_warning(problem));
    }
    let wav = kinds.contains(&Kind::Wav);
    if wav && chosen.provider.audio_sample_rate().is_none() {
        return Err(Failure::Environment(format!(
            "-o wav: {} makes no audio (install the Debian package espeak-ng and use --speech auto or espeak)",
            chosen.provider.name()
        )));
    }
    let mut pipeline = Pipeline::new(&body, chosen.provider.as_ref());
    pipeline.fps = args.fps;
    pipeline.audio = if wav {
        AudioWanted::Required
    } else {
        AudioWanted::None
    };
    pipeline.strict_speech = args.speech == ProviderChoice::Espeak;

    let jobs = args.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Failure::Environment(format!("cannot start {jobs} worker threads: {e}")))?;
    let progress = Progress::new(args.inputs.len());
    let start = Instant::now();
    let results: Vec<Result<Done, Failed>> = pool.install(|| {
        args.inputs
            .par_iter()
            .zip(&stems)
            .map(|(input, stem)| {
                let result = realize_one(&pipeline, input, &args.out_dir, stem, &kinds);
                progress.finished(input, &result);
                result
            })
            .collect()
    });
    progress.close();
    let seconds = start.elapsed().as_secs_f64();
    summarize(&args.inputs, &results, seconds, jobs)
}

/// The stem every input's outputs are named after; two inputs with one
/// stem would overwrite each other's outputs, so they are refused.
fn output_stems(inputs: &[PathBuf]) -> Result<Vec<String>, Failure> {
    let mut seen: HashMap<String, &Path> = HashMap::new();
    let mut stems = Vec::with_capacity(inputs.len());
    for input in inputs {
        let stem = input
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty())
            .ok_or_else(|| Failure::BadInput(format!("{}: not a file name", input.display())))?;
        if let Some(first) = seen.insert(stem.clone(), input) {
            return Err(Failure::BadInput(format!(
                "{} and {} would both write {stem}.*: give the inputs distinct names (nothing was written)",
                first.display(),
                input.display()
            )));
        }
        stems.push(stem);
    }
    Ok(stems)
}

/// Realizes one input and writes its outputs (all or none of them).
fn realize_one(
    pipeline: &Pipeline,
    input: &Path,
    out_dir: &Path,
    stem: &str,
    kinds: &[Kind],
) -> Result<Done, Failed> {
    let name = input.display().to_string();
    let text = std::fs::read_to_string(input).map_err(|e| Failed {
        message: format!("{name}: cannot read: {e}"),
        bad_input: true,
    })?;
    let path = |kind: &Kind| out_dir.join(format!("{stem}.{}", kind.extension()));
    let environment = |f: Failure| Failed {
        bad_input: f.exit_code() == 2,
        message: f.to_string(),
    };
    let clip_paths: Vec<PathBuf> = kinds
        .iter()
        .filter(|k| matches!(k, Kind::Clip(_)))
        .map(path)
        .collect();
    // The animation files are written as the frames are rendered, staged
    // until every output of the file is complete.
    let mut clips = ClipOutputs::open(&clip_paths, None).map_err(environment)?;
    let streamed = pipeline
        .realize_into(&name, &text, &mut clips)
        .map_err(|refusal| {
            let why = refusal.problem.to_string();
            Failed {
                bad_input: refusal.problem.is_input_error(),
                // Reading errors name the file already (with line and column).
                message: if why.starts_with(&name) {
                    why
                } else {
                    format!("{name}: {why}")
                },
            }
        })?;
    let realized = &streamed.realization;
    let Some(rendered) = streamed.rendered else {
        return Err(Failed {
            message: format!("{name}: no animation was made"),
            bad_input: false,
        });
    };
    let mut staged = clips.finish(None).map_err(environment)?;
    if kinds.contains(&Kind::Wav) {
        let wav = realized
            .wav()
            .unwrap_or_else(|| Err("no audio was made".into()))
            .map_err(|e| Failed {
                message: format!("{name}: {e}"),
                bad_input: false,
            })?;
        let file = Rendered {
            path: path(&Kind::Wav),
            content: Content::Bytes(wav),
        };
        staged.extend(stage(std::slice::from_ref(&file)).map_err(environment)?);
    }
    commit(staged).map_err(environment)?;
    Ok(Done {
        frames: rendered.frames,
        warnings: realized.warnings.len(),
    })
}

/// A progress bar on a terminal, a line per finished file otherwise.
struct Progress {
    bar: Option<ProgressBar>,
    total: usize,
    count: Mutex<usize>,
}

impl Progress {
    fn new(total: usize) -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(total as u64);
            if let Ok(style) = ProgressStyle::with_template(
                "{bar:40} {pos}/{len} files, {elapsed} ({eta} left) {msg}",
            ) {
                bar.set_style(style);
            }
            bar
        });
        Progress {
            bar,
            total,
            count: Mutex::new(0),
        }
    }

    fn finished(&self, input: &Path, result: &Result<Done, Failed>) {
        let line = match result {
            Ok(done) => format!(
                "{}: {} frames, {} warning(s)",
                input.display(),
                done.frames,
                done.warnings
            ),
            Err(failed) => format!("error: {}", failed.message),
        };
        let mut count = self.count.lock().unwrap_or_else(|p| p.into_inner());
        *count += 1;
        match &self.bar {
            Some(bar) => {
                if result.is_err() {
                    bar.println(&line);
                }
                bar.set_message(input.display().to_string());
                bar.inc(1);
            }
            None => eprintln!("[{}/{}] {line}", *count, self.total),
        }
    }

    fn close(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// Prints the summary table; the failure when any file failed (bad input
/// when every failure was the input's).
fn summarize(
    inputs: &[PathBuf],
    results: &[Result<Done, Failed>],
    seconds: f64,
    jobs: usize,
) -> Result<(), Failure> {
    let done: Vec<&Done> = results.iter().filter_map(|r| r.as_ref().ok()).collect();
    let failed: Vec<&Failed> = results.iter().filter_map(|r| r.as_ref().err()).collect();
    let frames: usize = done.iter().map(|d| d.frames).sum();
    let warnings: usize = done.iter().map(|d| d.warnings).sum();
    println!("| files | realized | frames | warnings | failures | time | jobs |");
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    println!(
        "| {} | {} | {frames} | {warnings} | {} | {seconds:.2} s | {jobs} |",
        inputs.len(),
        done.len(),
        failed.len()
    );
    if failed.is_empty() {
        return Ok(());
    }
    let message = format!(
        "{} of {} file(s) failed (see above)",
        failed.len(),
        inputs.len()
    );
    if failed.iter().all(|f| f.bad_input) {
        Err(Failure::BadInput(message))
    } else {
        Err(Failure::Environment(message))
    }
}
