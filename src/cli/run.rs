//! `knotwork run PROGRAM`: run a parametric (`.knot`) or segment-level (`.seg`) program on the
//! simulated cell (default) or a real arm (`--port`), driving the arm through the serial client
//! exactly as a real one would be driven. Prints progress per command and ends with the knot
//! graph vision sees; `--dry-run` sends nothing and draws every command's projected motion (a
//! `.seg`: every phase planned ahead on predicted ropes, `tying::plan_ahead`).

use super::CliError;
use crate::camera::Camera;
use crate::cell::runner::{Step, run_program};
use crate::cell::{ArmWorkcell, SimulatedOptions, Workcell};
use crate::lang::parametric::{Command, Program, parse};
use crate::lang::segment_compile::compile_text;
use crate::session::{CellSettings, CommandRecord, Session, now};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The program: `.knot` (parametric) or `.seg` (segment-level, compiled first).
    pub program: PathBuf,
    /// Seed of the simulated rope's random starting state.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Rope preset of the simulated cell (nylon-6mm, nylon-12mm, …).
    #[arg(long, default_value = "nylon-6mm")]
    pub rope: String,
    /// The simulated rope's length in metres instead of the preset's 1 m (the same mass per
    /// metre).
    #[arg(long, conflicts_with = "port")]
    pub length: Option<f64>,
    /// Lay the simulated rope along this rope file's centreline instead of a random start.
    #[arg(long, conflicts_with = "port")]
    pub start: Option<PathBuf>,
    /// A real arm's serial port (e.g. /dev/ttyUSB0); without it, the simulated cell.
    #[arg(long)]
    pub port: Option<String>,
    /// Line speed for --port.
    #[arg(long, default_value_t = crate::robot::port::DEFAULT_BAUD)]
    pub baud: u32,
    /// With --port: the image file a real camera keeps up to date.
    #[arg(long)]
    pub image: Option<PathBuf>,
    /// With --port: the camera's calibration (JSON, docs/formats.md); default: the simulated camera.
    #[arg(long)]
    pub camera: Option<PathBuf>,
    /// Where the standing end leaves the image, `U,V` in pixels (where the rope is clamped off
    /// the table); the simulated cell knows its pin.
    #[arg(long, value_parser = super::trace::parse_pixel)]
    pub standing: Option<crate::geometry::P2>,
    /// Write the controller transcript here (also on failure, up to the fault).
    #[arg(long)]
    pub transcript: Option<PathBuf>,
    /// Record a session in sessions/NAME/ (program, commands, transcript, frames).
    #[arg(long)]
    pub session: Option<String>,
    /// Send nothing: plan every command on the first image and draw the projected motion. For
    /// a `.seg` run closed-loop: plan every statement ahead, each phase on the rope the one
    /// before is predicted to leave, and draw one tile per phase.
    #[arg(long)]
    pub dry_run: bool,
    /// With --dry-run: where to write the drawing.
    #[arg(long, requires = "dry_run")]
    pub overlay: Option<PathBuf>,
    /// Run a `.seg` program's compiled commands open-loop (pass 2's fixed commands) instead of
    /// interpreting it statement by statement against what the camera sees.
    #[arg(long)]
    pub open_loop: bool,
    /// Skip the closed-loop run's preparation (drawing the free end into the working area).
    #[arg(long)]
    pub no_prepare: bool,
    /// Draw the simulated cell's physical world around the preset for the seed, as `trials`
    /// does (the reality gap), to replay one trial.
    #[arg(long, conflicts_with = "port")]
    pub reality_gap: bool,
    /// Print the closed-loop run's record (each statement's intended and observed codes,
    /// attempts, recoveries, failure) as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Loads a program file; `.seg` files are compiled. Returns the program and, for `.seg`, the
/// intended final Gauss code.
pub(crate) fn load_any_program(path: &Path) -> Result<(Program, Option<String>), CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::io(format!("{}: cannot read the program: {e}", path.display())))?;
    let name = path.display().to_string();
    if path.extension().is_some_and(|e| e == "seg") {
        let c = compile_text(&text, &name).map_err(|d| CliError::rejected(d.to_string()))?;
        Ok((c.program, Some(c.final_gauss_code)))
    } else {
        let p = parse(&text, &name).map_err(|d| CliError::rejected(d.to_string()))?;
        for w in &p.warnings {
            eprintln!("{}", w.render(&name));
        }
        Ok((p, None))
    }
}

fn load_camera(path: &Option<PathBuf>) -> Result<Camera, CliError> {
    match path {
        None => Ok(Camera::default()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError::io(format!("{}: {e}", p.display())))?;
            serde_json::from_str(&text).map_err(|e| {
                CliError::rejected(format!(
                    "{}:{}:{}: error: not a camera: {e}",
                    p.display(),
                    e.line(),
                    e.column()
                ))
            })
        }
    }
}

/// The centreline of a `--start` rope file, if one is given.
pub(crate) fn load_start(
    path: Option<&Path>,
) -> Result<Option<Vec<crate::geometry::P3>>, CliError> {
    path.map(|p| {
        crate::knot::load_rope_file(p)
            .map(|r| r.centerline)
            .map_err(|e| CliError::io(e.to_string()))
    })
    .transpose()
}

/// Records one step of a run in the session: the command, its outcome, the image it took (if
/// any) with its code, and its line traffic.
fn record_step(
    s: &mut Session,
    index: usize,
    text: String,
    started: f64,
    result: &Result<crate::cell::Executed, crate::cell::CellError>,
) {
    let ex = result.as_ref().ok();
    let frame = ex
        .and_then(|e| e.frame.as_ref())
        .and_then(|f| s.add_frame(&f.image).ok());
    let gauss_code = ex
        .and_then(|e| e.frame.as_ref())
        .map(|f| f.graph.gauss_code());
    let _ = s.record(CommandRecord {
        index,
        text,
        clicks: vec![],
        started,
        finished: now(),
        outcome: match result {
            Ok(_) => "ok".to_string(),
            Err(e) => format!("error: {e}"),
        },
        preview: false,
        frame,
        gauss_code,
        transcript: ex.map(|e| e.transcript.clone()).unwrap_or_default(),
    });
}

pub fn run(a: RunArgs) -> Result<(), CliError> {
    let (program, intended) = load_any_program(&a.program)?;
    let mut cell = match &a.port {
        None => {
            let start = load_start(a.start.as_deref())?;
            ArmWorkcell::connect_simulated(&SimulatedOptions {
                seed: a.seed,
                rope: a.rope.clone(),
                start,
                gap: a
                    .reality_gap
                    .then(|| crate::sim::PhysicalDraw::draw(a.seed)),
                rope_length: a.length,
                ..SimulatedOptions::default()
            })
        }
        Some(port) => {
            let image = a.image.clone().ok_or_else(|| {
                CliError::rejected(
                    "--port needs --image: the file the camera writes its latest image to",
                )
            })?;
            ArmWorkcell::connect_serial(port, a.baud, image, load_camera(&a.camera)?)
        }
    }
    .map_err(|e| CliError::io(e.to_string()))?;
    if a.standing.is_some() {
        cell.set_standing_hint(a.standing);
    }
    eprintln!("connected: {}", cell.describe());
    let settings = match &a.port {
        None => CellSettings::Simulated {
            seed: a.seed,
            rope: a.rope.clone(),
        },
        Some(p) => CellSettings::Serial {
            port: p.clone(),
            baud: a.baud,
        },
    };
    let mut session = match &a.session {
        Some(name) => Some(
            Session::create(
                Path::new("sessions"),
                Some(name),
                if a.dry_run {
                    CellSettings::DryRun
                } else {
                    settings
                },
                Some(cell.camera().clone()),
                &program.to_text(),
            )
            .map_err(|e| CliError::io(e.to_string()))?,
        ),
        None => None,
    };
    let closed_loop = a.program.extension().is_some_and(|e| e == "seg") && !a.open_loop;
    let closed_loop_setup = |cell: &ArmWorkcell| -> Result<_, CliError> {
        let text = std::fs::read_to_string(&a.program)
            .map_err(|e| CliError::io(format!("{}: {e}", a.program.display())))?;
        let compiled = compile_text(&text, &a.program.display().to_string())
            .map_err(|d| CliError::rejected(d.to_string()))?;
        compiled
            .closed_loop_refusal()
            .map_err(|e| CliError::rejected(format!("{}: {e}", a.program.display())))?;
        let description = cell
            .cell_description(&a.rope)
            .map_err(|e| CliError::io(e.to_string()))?;
        let options = crate::tying::TieOptions {
            prepare: !a.no_prepare,
            ..Default::default()
        };
        Ok((compiled, description, options))
    };
    let result = if a.dry_run && closed_loop {
        let (compiled, description, options) = closed_loop_setup(&cell)?;
        plan_ahead(
            &mut cell,
            &compiled,
            description,
            &options,
            a.overlay.as_deref(),
            a.json,
        )
    } else if a.dry_run {
        dry_run(&mut cell, &program, a.overlay.as_deref())
    } else if closed_loop {
        let (compiled, description, options) = closed_loop_setup(&cell)?;
        tie_all(
            &mut cell,
            &compiled,
            description,
            &options,
            session.as_mut(),
            a.json,
        )
    } else {
        run_all(&mut cell, &program, session.as_mut())
    };
    if let Some(t) = &a.transcript {
        let text = cell.transcript().join("\n") + "\n";
        crate::session::write_atomically(t, text.as_bytes())
            .map_err(|e| CliError::io(format!("{}: {e}", t.display())))?;
    }
    let observed = result?;
    if let Some(observed) = observed {
        if let Some(f) = cell.frame() {
            let id = crate::knot::identify(&f.graph, crate::knot::Closure::Over);
            println!("knot (closed over): {}", id.name);
        }
        println!(
            "final gauss code: {}",
            if observed.is_empty() {
                "(no crossings)"
            } else {
                &observed
            }
        );
        if let Some(want) = intended {
            if want == observed {
                println!("matches the program's intended Gauss code");
            } else {
                println!("differs from the program's intended Gauss code {want}");
            }
        }
    }
    Ok(())
}

/// Interprets a segment-level program closed-loop, printing each look, command and attempt
/// (or the whole record as JSON) and recording them in the session; returns the final code.
fn tie_all(
    cell: &mut ArmWorkcell,
    compiled: &crate::lang::segment_compile::Compiled,
    description: crate::tying::CellDescription,
    options: &crate::tying::TieOptions,
    mut session: Option<&mut Session>,
    json: bool,
) -> Result<Option<String>, CliError> {
    use crate::tying::TieEvent;
    let mut index = 0;
    let mut started = now();
    let outcome = crate::tying::tie(cell, compiled, description, options, |ev| {
        let (text, result, line) = match &ev {
            TieEvent::Look { line, result } => ("create".to_string(), *result, *line),
            TieEvent::Command {
                line,
                command,
                result,
            } => (command.to_string(), *result, *line),
            TieEvent::Attempt { line, attempt } => {
                if !json {
                    println!(
                        "line {line}: {}: {} ({} of {} candidates predicted to work); intended {:?}, predicted {:?}, seen {:?}: {}",
                        attempt.phase,
                        attempt.choice,
                        attempt.predicted_ok,
                        attempt.candidates,
                        compiled
                            .statements
                            .iter()
                            .find(|s| s.line == *line)
                            .map_or("", |s| s.gauss_after.as_str()),
                        attempt.predicted_code.as_deref().unwrap_or("?"),
                        attempt.observed_code.as_deref().unwrap_or("?"),
                        attempt.outcome
                    );
                }
                return;
            }
        };
        index += 1;
        if let Some(s) = session.as_deref_mut() {
            record_step(s, index, format!("{text}  # line {line}"), started, result);
        }
        started = now();
    });
    if json {
        super::print_json(&serde_json::to_value(&outcome).unwrap_or_default());
    } else {
        for st in &outcome.statements {
            println!(
                "line {}: {}: intended {:?}, seen {:?}{}",
                st.line,
                st.text,
                st.intended_code,
                st.observed_code.as_deref().unwrap_or("?"),
                if st.recoveries > 0 {
                    format!(", {} recover(ies)", st.recoveries)
                } else {
                    String::new()
                }
            );
        }
    }
    if let Some((line, f)) = &outcome.failure {
        return Err(CliError::rejected(format!(
            "line {line}: {f}; the run stopped there (intended {:?}, seen {:?})",
            outcome
                .statements
                .last()
                .map_or("", |s| s.intended_code.as_str()),
            outcome
                .statements
                .last()
                .and_then(|s| s.observed_code.as_deref())
                .unwrap_or("?")
        )));
    }
    Ok(outcome.final_code)
}

/// Runs every command with progress on stdout; returns the final Gauss code.
fn run_all(
    cell: &mut ArmWorkcell,
    program: &Program,
    mut session: Option<&mut Session>,
) -> Result<Option<String>, CliError> {
    let total = program.statements.len();
    let mut started = now();
    let outcome = run_program(cell, program, |step| {
        let (index, text, result) = match step {
            Step::AddedImage { before, result } => {
                let which = if before { "initial" } else { "final" };
                if let Ok(ex) = result
                    && let Some(f) = &ex.frame
                {
                    println!(
                        "[{}/{total}] create ({which} image): {} segments, gauss code '{}'",
                        if before { 0 } else { total },
                        f.graph.segment_count(),
                        f.graph.gauss_code()
                    );
                }
                (
                    if before { 0 } else { total + 1 },
                    "create".to_string(),
                    result,
                )
            }
            Step::Command {
                index,
                line,
                command,
                result,
            } => {
                if let Ok(ex) = result {
                    let note = match &ex.frame {
                        Some(f) => format!(
                            ": {} segments, gauss code '{}' ({:.1} ms vision)",
                            f.graph.segment_count(),
                            f.graph.gauss_code(),
                            f.vision_ms
                        ),
                        None => String::new(),
                    };
                    println!("[{}/{total}] line {line}: {command}{note}", index + 1);
                }
                (index + 1, command.to_string(), result)
            }
        };
        if let Some(s) = session.as_deref_mut() {
            record_step(s, index, text, started, result);
        }
        started = now();
    });
    // A `create` whose image vision could not trace: keep the image in the session anyway.
    if outcome.failure.is_some()
        && let Some(s) = session
        && let Some(img) = cell.last_capture()
        && s.data
            .commands
            .last()
            .is_some_and(|c| c.text == "create" && c.frame.is_none())
        && let Ok(rel) = s.add_frame(img)
    {
        if let Some(c) = s.data.commands.last_mut() {
            c.frame = Some(rel);
        }
        let _ = s.save();
    }
    if let Some((i, line, e)) = outcome.failure {
        return Err(match program.statements.get(i) {
            Some(st) if line > 0 => CliError::rejected(format!(
                "command {} (line {line}: {}): {e}",
                i + 1,
                st.command
            )),
            _ => CliError::rejected(e.to_string()),
        });
    }
    Ok(outcome.final_gauss_code)
}

/// A `.seg` dry run: plans every statement ahead on predicted ropes (nothing sent), prints
/// each phase's choice and predicted code, and draws one tile per phase.
fn plan_ahead(
    cell: &mut ArmWorkcell,
    compiled: &crate::lang::segment_compile::Compiled,
    description: crate::tying::CellDescription,
    options: &crate::tying::TieOptions,
    overlay: Option<&Path>,
    json: bool,
) -> Result<Option<String>, CliError> {
    let run = crate::tying::plan_ahead(cell, compiled, description, options)
        .map_err(|f| CliError::rejected(format!("planning ahead: {f}")))?;
    if json {
        super::print_json(&serde_json::to_value(&run).map_err(|e| CliError::io(e.to_string()))?);
    } else {
        for (k, p) in run.phases.iter().enumerate() {
            println!(
                "[tile {}] line {}: {}: {} ({} of {} candidates predicted to work); intended {:?}, predicted {:?}; nothing sent",
                k + 1,
                p.line,
                p.phase,
                p.choice,
                p.predicted_ok,
                p.candidates,
                p.intended_code,
                p.predicted_code.as_deref().unwrap_or("?")
            );
        }
    }
    if let Some(out) = overlay {
        crate::tying::contact_sheet(&run)
            .save(out)
            .map_err(|e| CliError::io(format!("{}: {e}", out.display())))?;
        if !json {
            println!("overlay: {} (one tile per phase, in order)", out.display());
        }
    }
    if let Some((line, f)) = &run.failure {
        return Err(CliError::rejected(format!(
            "line {line}: planning ahead stopped: {f} (the predicted rope would be {:?}; the program means {:?})",
            run.predicted_code.as_deref().unwrap_or("?"),
            run.intended_code
        )));
    }
    if !json {
        let predicted = run.predicted_code.as_deref().unwrap_or("?");
        println!(
            "predicted final gauss code: {} ({} the program's intended {:?}; nothing was sent)",
            if predicted.is_empty() {
                "(no crossings)"
            } else {
                predicted
            },
            if predicted == run.intended_code {
                "matches"
            } else {
                "differs from"
            },
            run.intended_code
        );
    }
    // Nothing was run: there is no observed result to report.
    Ok(None)
}

/// Plans every command on the first image without sending anything, and draws them.
fn dry_run(
    cell: &mut ArmWorkcell,
    program: &Program,
    overlay: Option<&Path>,
) -> Result<Option<String>, CliError> {
    cell.execute(&Command::Create)
        .map_err(|e| CliError::rejected(format!("image: {e}")))?;
    let plans = cell.dry_run(program).map_err(|(i, e)| {
        let st = &program.statements[i];
        CliError::rejected(format!(
            "command {} (line {}: {}): {e}",
            i + 1,
            st.line,
            st.command
        ))
    })?;
    for (i, (st, steps)) in program.statements.iter().zip(&plans).enumerate() {
        println!(
            "[{}/{}] line {}: {} — {} arm step(s), nothing sent",
            i + 1,
            program.statements.len(),
            st.line,
            st.command,
            steps.len()
        );
    }
    if let Some(out) = overlay {
        let img = cell
            .dry_run_overlay(program)
            .map_err(|(_, e)| CliError::rejected(e.to_string()))?;
        img.save(out)
            .map_err(|e| CliError::io(format!("{}: {e}", out.display())))?;
        println!("overlay: {}", out.display());
    }
    Ok(None)
}
