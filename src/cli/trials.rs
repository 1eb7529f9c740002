//! `knotwork trials PROGRAM`: how robustly a program ties — run it on the simulated cell from
//! many random starting states and rope presets, and count how often the rope ends as intended.
//!
//! Success is judged on the simulated rope itself (its true signed Gauss code, from the physics
//! state), against the program's intended code (`.seg`) or `--expect-code`; vision's verdict is
//! reported beside it, so a failure of the eyes is told apart from a failure of the hands.

use super::{CliError, print_json};
use crate::cell::runner::run_program;
use crate::cell::{ArmWorkcell, SimulatedOptions};
use crate::lang::parametric::Program;
use crate::lang::segment_compile::Compiled;
use crate::tying::{TieOptions, tie};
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
    /// The rope's length in metres instead of the preset's 1 m (the same rope, the same mass
    /// per metre); the planner is told it, as an operator knows the rope bought.
    #[arg(long)]
    pub length: Option<f64>,
    /// Lay the rope along this rope file's centreline instead of a random start (every seed
    /// then differs only in its physical draw).
    #[arg(long)]
    pub start: Option<PathBuf>,
    /// The signed Gauss code that counts as success (default: a `.seg` program's intended one).
    #[arg(long, conflicts_with = "expect_knot")]
    pub expect_code: Option<String>,
    /// Count a run as a success when the rope, closed over, is this knot (e.g. `4_1`, `3_1*`).
    #[arg(long)]
    pub expect_knot: Option<String>,
    /// Turn the reality gap off: the world exactly the preset, the camera exactly nominal.
    #[arg(long)]
    pub no_gap: bool,
    /// Run a `.seg` program's compiled commands open-loop (pass 2's fixed commands), as
    /// before the interpreter, for comparison.
    #[arg(long)]
    pub open_loop: bool,
    /// Skip the preparation step of a closed-loop run.
    #[arg(long)]
    pub no_prepare: bool,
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

/// What one trial did, in the terms of the tally.
struct TrialResult {
    /// The run stopped on an error: (source line, kind, words).
    failure: Option<(usize, String, String)>,
    seen: Option<String>,
    statements: serde_json::Value,
}

enum Loaded {
    Parametric(Program),
    Segment(Box<Compiled>),
}

pub fn run(a: TrialsArgs) -> Result<(), CliError> {
    let (loaded, intended) = load(&a.program)?;
    let expect = match &a.expect_knot {
        Some(k) => format!("knot {k}"),
        None => a.expect_code.clone().or(intended).ok_or_else(|| {
            CliError::rejected(
                "a .knot program has no intended result: give --expect-code 'U1+ O1+' or --expect-knot 3_1",
            )
        })?,
    };
    for r in &a.ropes {
        let spec =
            crate::sim::RopeSpec::preset(r).map_err(|e| CliError::rejected(e.to_string()))?;
        if let Some(l) = a.length {
            spec.with_length(l)
                .map_err(|e| CliError::rejected(format!("--length: {e}")))?;
        }
    }
    let start = super::run::load_start(a.start.as_deref())?;
    let mut tallies: BTreeMap<String, Tally> = BTreeMap::new();
    let mut rows = Vec::new();
    for rope in &a.ropes {
        for seed in a.first_seed..a.first_seed + a.seeds {
            let t = tallies.entry(rope.clone()).or_default();
            t.runs += 1;
            let wall = std::time::Instant::now();
            let gap = (!a.no_gap).then(|| crate::sim::PhysicalDraw::draw(seed));
            let (mut cell, judge) = ArmWorkcell::connect_simulated_judged(&SimulatedOptions {
                seed,
                rope: rope.clone(),
                start: start.clone(),
                gap: gap.clone(),
                rope_length: a.length,
                ..SimulatedOptions::default()
            })
            .map_err(|e| CliError::io(e.to_string()))?;
            let r = run_one(&mut cell, &loaded, rope, &a)?;
            let true_graph = judge.true_graph();
            let (slips, jams) = judge.true_slips();
            let truth = true_graph.as_ref().map(|g| g.gauss_code());
            let knot = true_graph
                .as_ref()
                .map(|g| crate::knot::identify(g, crate::knot::Closure::Over).name);
            let tied = judged_tied(
                r.failure.is_some(),
                &a.expect_knot,
                &expect,
                truth.as_deref(),
                knot.as_deref(),
            );
            let agreed = r.seen.is_some() && r.seen == truth;
            t.tied += usize::from(tied);
            t.vision_agreed += usize::from(agreed);
            match &r.failure {
                Some((_, kind, _)) => *t.failures.entry(kind.clone()).or_default() += 1,
                None if !tied => *t.failures.entry("tied something else".into()).or_default() += 1,
                None => {}
            }
            let wall_s = wall.elapsed().as_secs_f64();
            {
                let line = format!(
                    "{rope} seed {seed}: {} (rope {} = {}, vision {}){} [{wall_s:.0} s]",
                    if tied { "tied" } else { "not tied" },
                    knot.as_deref().unwrap_or("?"),
                    truth
                        .as_deref()
                        .map_or("?", |c| if c.is_empty() { "-" } else { c }),
                    r.seen
                        .as_deref()
                        .map_or("?", |c| if c.is_empty() { "-" } else { c }),
                    r.failure
                        .as_ref()
                        .map(|(line, _, w)| format!(": line {line}: {w}"))
                        .unwrap_or_default()
                );
                // With --json the table goes to stdout at the end; progress to stderr.
                if a.json {
                    eprintln!("{line}");
                } else {
                    println!("{line}");
                }
            }
            rows.push(serde_json::json!({
                "rope": rope, "seed": seed, "tied": tied, "knot": knot,
                "true_gauss_code": truth, "seen_gauss_code": r.seen,
                "failure": r.failure.as_ref().map(|f| &f.2),
                "failure_kind": r.failure.as_ref().map(|f| &f.1),
                "failure_line": r.failure.as_ref().map(|f| f.0),
                "statements": r.statements,
                "physical_draw": gap,
                "slips": slips, "jams": jams,
                "wall_s": wall_s,
            }));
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
        print_json(&serde_json::json!({
            "program": a.program.display().to_string(), "expect": expect,
            "closed_loop": matches!(loaded, Loaded::Segment(_)) && !a.open_loop,
            "reality_gap": !a.no_gap,
            "rope_length_m": a.length,
            "trials": rows, "summary": summary,
        }));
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

fn load(path: &std::path::Path) -> Result<(Loaded, Option<String>), CliError> {
    if path.extension().is_some_and(|e| e == "seg") {
        let text = std::fs::read_to_string(path).map_err(|e| {
            CliError::io(format!("{}: cannot read the program: {e}", path.display()))
        })?;
        let c = crate::lang::segment_compile::compile_text(&text, &path.display().to_string())
            .map_err(|d| CliError::rejected(d.to_string()))?;
        let intended = c.final_gauss_code.clone();
        Ok((Loaded::Segment(Box::new(c)), Some(intended)))
    } else {
        let (p, i) = super::run::load_any_program(path)?;
        Ok((Loaded::Parametric(p), i))
    }
}

fn run_one(
    cell: &mut ArmWorkcell,
    loaded: &Loaded,
    rope: &str,
    a: &TrialsArgs,
) -> Result<TrialResult, CliError> {
    match loaded {
        Loaded::Segment(c) if !a.open_loop => {
            c.closed_loop_refusal().map_err(CliError::rejected)?;
            let description = cell
                .cell_description(rope)
                .map_err(|e| CliError::io(e.to_string()))?;
            let options = TieOptions {
                prepare: !a.no_prepare,
                ..TieOptions::default()
            };
            let out = tie(cell, c, description, &options, |_| {});
            Ok(TrialResult {
                failure: out
                    .failure
                    .as_ref()
                    .map(|(line, f)| (*line, f.kind().to_string(), f.to_string())),
                seen: out.final_code.clone(),
                statements: serde_json::to_value(&out.statements).unwrap_or_default(),
            })
        }
        Loaded::Segment(c) => Ok(parametric(cell, &c.program)),
        Loaded::Parametric(p) => Ok(parametric(cell, p)),
    }
}

fn parametric(cell: &mut ArmWorkcell, program: &Program) -> TrialResult {
    let outcome = run_program(cell, program, |_| {});
    TrialResult {
        failure: outcome
            .failure
            .as_ref()
            .map(|(_, line, e)| (*line, failure_kind(&e.0).to_string(), e.0.clone())),
        seen: outcome.final_gauss_code,
        statements: serde_json::Value::Null,
    }
}

/// Whether a trial tied: the simulated rope is the expected knot (or has the expected code),
/// and the run did not stop on an error — a run that stopped is never a success, however the
/// rope happens to lie.
fn judged_tied(
    stopped: bool,
    expect_knot: &Option<String>,
    expect_code: &str,
    truth: Option<&str>,
    knot: Option<&str>,
) -> bool {
    !stopped
        && match expect_knot {
            Some(k) => knot == Some(k.as_str()),
            None => truth == Some(expect_code),
        }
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
    use super::{failure_kind, judged_tied};

    #[test]
    fn a_run_that_stopped_is_never_tied_however_the_rope_lies() {
        let code = "U1+ O1+";
        assert!(judged_tied(false, &None, code, Some(code), Some("unknot")));
        assert!(!judged_tied(true, &None, code, Some(code), Some("unknot")));
        assert!(!judged_tied(
            false,
            &None,
            code,
            Some("U1- O1-"),
            Some("unknot")
        ));
        let knot = Some("4_1".to_string());
        assert!(judged_tied(false, &knot, "", None, Some("4_1")));
        assert!(!judged_tied(true, &knot, "", None, Some("4_1")));
    }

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
