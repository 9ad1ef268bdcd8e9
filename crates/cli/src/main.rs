//! The `gestus` command-line tool: parses arguments and calls the stage
//! libraries; no animation maths lives here.

mod clip_outputs;
mod commands;
mod failure;
mod input;
mod output;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// gestus: plans and animates lifelike gestures of a 59-joint virtual human
/// (Kopp & Wachsmuth's model) and writes them as BVH, glTF 2.0 or JSON.
#[derive(Parser)]
#[command(name = "gestus", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Realize many BML or MURML files in parallel into a directory (a summary table at the end).
    Batch(commands::batch::Args),
    /// Check a clip's wrist strokes against the lifelikeness bands (LIFELIKE checks 1-9).
    Analyze(commands::analyze::Args),
    /// Print the body's joints and degrees of freedom.
    Body(commands::body::Args),
    /// Write a joint-space demo animation (a wave from rest and back).
    Demo(commands::demo::Args),
    /// The gestuary: list gestures, show one as a movement plan, check a MURML file.
    Lexicon(commands::lexicon::Args),
    /// Draw wrist paths and speed profiles of a clip (.svg or .png).
    Plot(commands::plot::Args),
    /// Realize a BML 1.0 document: schedule, plan and answer with BML feedback.
    Realize(commands::realize::Args),
    /// Open the web viewer on a clip (.glb, .bvh or .json).
    View(commands::view::Args),
    /// Serve the viewer with a text box: type BML or MURML, press Play, watch it.
    Serve(commands::serve::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Analyze(args) => commands::analyze::run(args),
        Command::Batch(args) => commands::batch::run(args),
        Command::Body(args) => commands::body::run(args),
        Command::Demo(args) => commands::demo::run(args),
        Command::Lexicon(args) => commands::lexicon::run(args),
        Command::Plot(args) => commands::plot::run(args),
        Command::Realize(args) => commands::realize::run(args),
        Command::View(args) => commands::view::run(args),
        Command::Serve(args) => commands::serve::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("error: {failure}");
            ExitCode::from(failure.exit_code())
        }
    }
}
