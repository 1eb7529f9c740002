//! `knotwork graph ROPE.json [--json]`.

use super::{CliError, print_json};
use crate::knot::{KnotGraph, load_rope_file};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct GraphArgs {
    /// Rope file: JSON `[[x,y,z], ...]` or `{"centerline": [...], "diameter": d}` (metres).
    pub rope: PathBuf,
    /// Print the graph as JSON (docs/formats.md).
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: GraphArgs) -> Result<(), CliError> {
    let rope = load_rope_file(&a.rope).map_err(|e| CliError::io(e.to_string()))?;
    let graph = KnotGraph::from_centerline(&rope.centerline)
        .map_err(|e| CliError::rejected(format!("{}: {e}", a.rope.display())))?;
    if a.json {
        print_json(&graph.to_json());
    } else {
        println!("{graph}");
    }
    Ok(())
}
