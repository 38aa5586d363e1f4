//! The `segment` command line: decompose meshes into parts, score segmentations against
//! the Princeton benchmark, describe meshes, correct a segmentation by hand.
//!
//! - [`args`]: the clap types; every field of [`decompose::Params`] is an option.
//! - [`run`]: the default command, many files in parallel with one progress bar.
//! - [`outputs`]: where an input's files go and their staged writing, the PNG, and the guards
//!   on the output folder; the `.seg`, the coloured PLY and the parts are [`crate::export`]'s,
//!   shared with the window.
//! - `report`: an input's summary line, its `--json` record and the `NAME.json` schema.
//! - [`staging`]: an input's outputs written all or none.
//! - [`eval`], [`info`], [`edit`]: the subcommands.
//!
//! Results go to stdout (a line per input, or JSON with `--json`); progress and errors go
//! to stderr, an error on one line naming the file.

pub mod args;
pub mod edit;
pub mod eval;
pub mod info;
pub mod outputs;
mod report;
pub mod run;
pub mod staging;

use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C; the decomposition polls it between splits and the writers before each file.
static CANCEL: AtomicBool = AtomicBool::new(false);

/// Parses the process's arguments, runs the command and gives the exit code: 0 on success,
/// 1 when an input failed, 2 for a bad command line, 130 when interrupted.
pub fn main() -> ExitCode {
    let (cli, matches) = args::Cli::parse_with_matches();
    // A first Ctrl-C asks the run to stop at the next safe point (every file is written
    // under a temporary name and renamed, so nothing is left half-written); a second one
    // ends the process at once for a user who does not want to wait.
    let handler = ctrlc::set_handler(|| {
        if CANCEL.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\nsegment: interrupted, stopping (Ctrl-C again to quit at once)");
    });
    if let Err(e) = handler {
        eprintln!("warning: Ctrl-C will not stop cleanly: {e}");
    }
    let outcome = match &cli.command {
        Some(args::Command::Eval(a)) => eval::eval(a),
        Some(args::Command::Info(a)) => Ok(info::info(a)),
        Some(args::Command::Edit(a)) => edit::edit(a),
        None => (cli.segment.decompose)
            .checked_params(&matches)
            .and_then(|params| run::segment(&cli.segment, &params, &CANCEL)),
    };
    match outcome {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("error: {}", run::chain_text(&e));
            ExitCode::from(1)
        }
    }
}
