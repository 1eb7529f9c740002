//! `knotwork check FILE`: parse a program; exit 0 with a one-line summary or 1 with every
//! diagnostic.

use super::CliError;
use crate::lang::parametric::{Command, parse};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// A parametric program (`.knot`).
    pub program: PathBuf,
}

/// Reads and parses a program file, rendering diagnostics (errors) into the CLI error.
pub(crate) fn load_program(
    path: &std::path::Path,
) -> Result<crate::lang::parametric::Program, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::io(format!("{}: cannot read the program: {e}", path.display())))?;
    let p =
        parse(&text, &path.display().to_string()).map_err(|d| CliError::rejected(d.to_string()))?;
    for w in &p.warnings {
        eprintln!("{}", w.render(&path.display().to_string()));
    }
    Ok(p)
}

pub fn run(a: CheckArgs) -> Result<(), CliError> {
    let p = load_program(&a.program)?;
    let count = |k: &str| p.commands().filter(|c| c.keyword() == k).count();
    let n = p.statements.len();
    let max_seg = p
        .commands()
        .filter_map(Command::segment_position)
        .map(|s| s.segment)
        .max();
    println!(
        "{}: ok, {n} command{} ({} grasp, {} move, {} drop, {} create){}{}",
        a.program.display(),
        if n == 1 { "" } else { "s" },
        count("grasp"),
        count("move"),
        count("drop"),
        count("create"),
        max_seg
            .map(|m| format!(", segments up to {m}"))
            .unwrap_or_default(),
        if p.warnings.is_empty() {
            String::new()
        } else {
            format!(", {} warning(s)", p.warnings.len())
        },
    );
    Ok(())
}
