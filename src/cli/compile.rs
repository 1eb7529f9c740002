//! `knotwork compile PROGRAM.seg [-o OUT.knot] [--json]`: the segment-level language compiled
//! (two passes, paper §6) to a parametric program.

use super::{CliError, print_json};
use crate::lang::segment_compile::compile_text;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct CompileArgs {
    /// A segment-level program (`.seg`).
    pub program: PathBuf,
    /// Write the parametric program here (default: print it).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Print JSON: the program text, the intended Gauss code after each statement and at the end.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: CompileArgs) -> Result<(), CliError> {
    let text = std::fs::read_to_string(&a.program).map_err(|e| {
        CliError::io(format!(
            "{}: cannot read the program: {e}",
            a.program.display()
        ))
    })?;
    let c = compile_text(&text, &a.program.display().to_string())
        .map_err(|d| CliError::rejected(d.to_string()))?;
    if let Some(out) = &a.output {
        crate::session::write_atomically(out, c.text.as_bytes())
            .map_err(|e| CliError::io(format!("{}: cannot write: {e}", out.display())))?;
    }
    if a.json {
        print_json(&serde_json::json!({
            "parametric": c.text,
            "commands": c.program.statements.len(),
            "final_gauss_code": c.final_gauss_code,
            "gauss_after": c.gauss_after.iter().map(|(line, g)| serde_json::json!({"line": line, "gauss_code": g})).collect::<Vec<_>>(),
        }));
    } else if a.output.is_none() {
        print!("{}", c.text);
        eprintln!("intended Gauss code: {}", c.final_gauss_code);
    } else {
        println!(
            "{}: {} parametric commands; intended Gauss code {}",
            a.output
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            c.program.statements.len(),
            c.final_gauss_code
        );
    }
    Ok(())
}
