//! The `knotwork` command line: one subcommand per tool, each with `--help`, and `--json`
//! where a machine reads the answer. Each subcommand lives in its own file here and returns
//! `Result<(), CliError>`; `main` prints the error and sets the exit code.

mod bind;
mod check;
mod graph;
mod gui;

use clap::{Parser, Subcommand};

/// A workbench for programming a robot arm to tie knots in rope.
#[derive(Parser, Debug)]
#[command(name = "knotwork", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Build the knot graph of a rope file: segments, crossings, signed Gauss code.
    Graph(graph::GraphArgs),
    /// Check a parametric program: exit 0 with a summary, or 1 with every diagnostic.
    Check(check::CheckArgs),
    /// Bind a parametric program to a static rope and print each command's geometry.
    Bind(bind::BindArgs),
    /// Open the workbench window (also what `knotwork` with no subcommand does).
    Gui(gui::GuiArgs),
}

/// A failed command: the message to print and the exit code (1 = the input was rejected,
/// 2 = usage or I/O).
#[derive(Debug)]
pub struct CliError {
    pub message: String,
    pub code: i32,
}

impl CliError {
    pub fn rejected(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            code: 1,
        }
    }
    pub fn io(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            code: 2,
        }
    }
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Some(Command::Graph(a)) => graph::run(a),
        Some(Command::Check(a)) => check::run(a),
        Some(Command::Bind(a)) => bind::run(a),
        Some(Command::Gui(a)) => gui::run(a),
        None => gui::run(gui::GuiArgs::default()),
    }
}

/// Prints a JSON value, pretty.
pub(crate) fn print_json(v: &serde_json::Value) {
    println!(
        "{}",
        serde_json::to_string_pretty(v).unwrap_or_else(|_| v.to_string())
    );
}
