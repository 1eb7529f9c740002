//! `knotwork trials PROGRAM`: how robustly a program ties — run it on the simulated cell from
//! many random starting states and rope presets, and count how often the rope ends as intended.
//!
//! Success is judged on the simulated rope itself (its true signed Gauss code, from the physics
//! state), against the program's intended code (`.seg`) or `--expect-code`; vision's verdict is
//! reported beside it, so a failure of the eyes is told apart from a failure of the hands.

use super::{CliError, print_json};
use crate::cell::runner::run_program;
use crate::cell::{ArmWorkcell, SimulatedOptions};
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct TrialsArgs {
    /// The program: `.knot` or `.seg`.
    pub program: PathBuf,
    /// How many starting states per rope.
    #[arg(long, default_value_t = 10)]
    pub seeds: u64,
    /// The first seed.
    #[arg(long, default_value_t = 1)]
    pub first_seed: u64,
    /// Rope presets, comma-separated (default: the paper's two nylon ropes).
    #[arg(long, value_delimiter = ',', default_value = "nylon-6mm,nylon-12mm")]
    pub ropes: Vec<String>,
    /// The signed Gauss code that counts as success (default: a `.seg` program's intended one).
    #[arg(long, conflicts_with = "expect_knot")]
    pub expect_code: Option<String>,
    /// Count a run as a success when the rope, closed over, is this knot (e.g. `4_1`, `3_1*`).
    #[arg(long)]
    pub expect_knot: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Default)]
struct Tally {
    runs: usize,
    tied: usize,
    vision_agreed: usize,
    failures: BTreeMap<String, usize>,
}

pub fn run(a: TrialsArgs) -> Result<(), CliError> {
    let (program, intended) = super::run::load_any_program(&a.program)?;
    let expect = match &a.expect_knot {
        Some(k) => format!("knot {k}"),
        None => a.expect_code.clone().or(intended).ok_or_else(|| {
            CliError::rejected(
                "a .knot program has no intended result: give --expect-code 'U1+ O1+' or --expect-knot 3_1",
            )
        })?,
    };
    for r in &a.ropes {
        crate::sim::RopeSpec::preset(r).map_err(|e| CliError::rejected(e.to_string()))?;
    }
    let mut tallies: BTreeMap<String, Tally> = BTreeMap::new();
    let mut rows = Vec::new();
    for rope in &a.ropes {
        for seed in a.first_seed..a.first_seed + a.seeds {
            let t = tallies.entry(rope.clone()).or_default();
            t.runs += 1;
            let mut cell = ArmWorkcell::connect_simulated(&SimulatedOptions {
                seed,
                rope: rope.clone(),
                ..SimulatedOptions::default()
            })
            .map_err(|e| CliError::io(e.to_string()))?;
            let outcome = run_program(&mut cell, &program, |_| {});
            let true_graph = cell
                .world()
                .and_then(|w| w.lock().ok().and_then(|w| w.knot_graph().ok()));
            let truth = true_graph.as_ref().map(|g| g.gauss_code());
            let knot = true_graph
                .as_ref()
                .map(|g| crate::knot::identify(g, crate::knot::Closure::Over).name);
            let tied = match &a.expect_knot {
                Some(k) => knot.as_deref() == Some(k.as_str()),
                None => truth.as_deref() == Some(expect.as_str()),
            };
            let seen = outcome.final_gauss_code.clone();
            let agreed = seen.is_some() && seen == truth;
            t.tied += usize::from(tied);
            t.vision_agreed += usize::from(agreed);
            let why = match &outcome.failure {
                Some((_, _, e)) => {
                    *t.failures
                        .entry(failure_kind(&e.0).to_string())
                        .or_default() += 1;
                    Some(e.0.clone())
                }
                None if !tied => {
                    *t.failures.entry("tied something else".into()).or_default() += 1;
                    None
                }
                None => None,
            };
            if !a.json {
                println!(
                    "{rope} seed {seed}: {} (rope {} = {}, vision {}){}",
                    if tied { "tied" } else { "not tied" },
                    knot.as_deref().unwrap_or("?"),
                    truth
                        .as_deref()
                        .map_or("?", |c| if c.is_empty() { "-" } else { c }),
                    seen.as_deref()
                        .map_or("?", |c| if c.is_empty() { "-" } else { c }),
                    why.as_ref().map(|w| format!(": {w}")).unwrap_or_default()
                );
            }
            let why_kind = why.as_deref().map(failure_kind);
            rows.push(serde_json::json!({"rope": rope, "seed": seed, "tied": tied, "knot": knot, "true_gauss_code": truth, "seen_gauss_code": seen, "failure": why, "failure_kind": why_kind}));
        }
    }
    let summary: Vec<_> = tallies
        .iter()
        .map(|(rope, t)| {
            serde_json::json!({
                "rope": rope, "runs": t.runs, "tied": t.tied,
                "success_rate": t.tied as f64 / t.runs.max(1) as f64,
                "vision_agreement_rate": t.vision_agreed as f64 / t.runs.max(1) as f64,
                "failures": t.failures,
            })
        })
        .collect();
    if a.json {
        print_json(
            &serde_json::json!({"program": a.program.display().to_string(), "expect": expect, "trials": rows, "summary": summary}),
        );
    } else {
        println!("intended: {expect}");
        for (rope, t) in &tallies {
            println!(
                "{rope}: tied {}/{} ({:.0}%), vision agreed with the rope {}/{}; failures: {:?}",
                t.tied,
                t.runs,
                100.0 * t.tied as f64 / t.runs.max(1) as f64,
                t.vision_agreed,
                t.runs,
                t.failures
            );
        }
    }
    Ok(())
}

/// A failure's kind, for the tally: what went wrong, not where.
fn failure_kind(message: &str) -> &'static str {
    // Vision first: its messages say "does not reach the image border".
    if message.starts_with("vision") {
        "vision"
    } else if message.contains("reach") {
        "out of the arm's reach"
    } else if message.contains("outside the workspace") {
        "outside the workspace box"
    } else if message.contains("past its limit") || message.contains("wrist range") {
        "joint limit"
    } else if message.contains("image") {
        "vision"
    } else if message.contains("segment") {
        "segment missing (the rope's structure changed)"
    } else {
        "controller or line"
    }
}

#[cfg(test)]
mod tests {
    use super::failure_kind;

    #[test]
    fn failure_kinds_name_the_cause() {
        assert_eq!(
            failure_kind("vision: the rope does not reach the image border, so ..."),
            "vision"
        );
        assert_eq!(
            failure_kind("command 3 (line 4): the grasp point is out of the arm's reach"),
            "out of the arm's reach"
        );
        assert_eq!(
            failure_kind("`grasp` refers to segment 2, but the rope has 1 segment"),
            "segment missing (the rope's structure changed)"
        );
    }
}
