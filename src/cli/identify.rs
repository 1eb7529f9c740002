//! `knotwork identify ROPE.json [--closure over|under|both] [--json]`.

use super::{CliError, print_json};
use crate::knot::identity::{Closure, identify, identify_both};
use crate::knot::{KnotGraph, load_rope_file};
use std::path::PathBuf;

/// Which closure(s) to name the knot with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ClosureArg {
    Over,
    Under,
    Both,
}

#[derive(clap::Args, Debug)]
pub struct IdentifyArgs {
    /// Rope file: JSON `[[x,y,z], ...]` or `{"centerline": [...], "diameter": d}` (metres).
    pub rope: PathBuf,
    /// How to join the rope's ends: an arc over everything (default), under, or both.
    #[arg(long, value_enum, default_value_t = ClosureArg::Over)]
    pub closure: ClosureArg,
    /// Print the identification as JSON (docs/formats.md).
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: IdentifyArgs) -> Result<(), CliError> {
    let rope = load_rope_file(&a.rope).map_err(|e| CliError::io(e.to_string()))?;
    let graph = KnotGraph::from_centerline(&rope.centerline)
        .map_err(|e| CliError::rejected(format!("{}: {e}", a.rope.display())))?;
    let one = |c: Closure| {
        let id = identify(&graph, c);
        if a.json {
            print_json(&id.to_json());
        } else {
            println!("{id}");
        }
    };
    match a.closure {
        ClosureArg::Over => one(Closure::Over),
        ClosureArg::Under => one(Closure::Under),
        ClosureArg::Both => {
            let both = identify_both(&graph);
            if a.json {
                print_json(&both.to_json());
            } else {
                println!("{}\n\n{}", both.over, both.under);
                if both.differ() {
                    println!(
                        "\nthe closures differ: the rope's ends are tucked inside the knot, so \
                         state the closure with the name"
                    );
                }
            }
        }
    }
    Ok(())
}
