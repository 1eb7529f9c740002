//! Running a whole program on a cell: an initial image when the program does not start with
//! one, every command in turn (the next one guiding each grasp's wrist yaw), and a final image,
//! so every run ends knowing what the rope became.

use super::{ArmWorkcell, CellError, Executed, Workcell};
use crate::lang::parametric::{Command, Program};

/// How a run went.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// Commands that completed (not counting the added first and last images).
    pub completed: usize,
    /// The first failure: command index (0-based in the program), source line, and why.
    pub failure: Option<(usize, usize, CellError)>,
    /// The Gauss code of the last image, if one was taken.
    pub final_gauss_code: Option<String>,
}

/// One step's report, for progress output and session records.
pub enum Step<'a> {
    /// An image the runner added (`before` = the initial one).
    AddedImage {
        before: bool,
        result: &'a Result<Executed, CellError>,
    },
    /// A program command.
    Command {
        index: usize,
        line: usize,
        command: &'a Command,
        result: &'a Result<Executed, CellError>,
    },
}

/// Runs `program` on `cell`, calling `report` after every step.
pub fn run_program(
    cell: &mut ArmWorkcell,
    program: &Program,
    mut report: impl FnMut(Step<'_>),
) -> RunOutcome {
    let mut out = RunOutcome {
        completed: 0,
        failure: None,
        final_gauss_code: None,
    };
    if program.commands().next() != Some(&Command::Create) {
        let r = cell.execute(&Command::Create);
        report(Step::AddedImage {
            before: true,
            result: &r,
        });
        if let Err(e) = r {
            out.failure = Some((0, 0, CellError(format!("initial image: {e}"))));
            return out;
        }
    }
    for (i, st) in program.statements.iter().enumerate() {
        let next = program.statements.get(i + 1).map(|s| &s.command);
        let r = cell.execute_with(&st.command, next);
        report(Step::Command {
            index: i,
            line: st.line,
            command: &st.command,
            result: &r,
        });
        match r {
            Ok(_) => out.completed += 1,
            Err(e) => {
                out.failure = Some((i, st.line, e));
                break;
            }
        }
    }
    if out.failure.is_none() && program.commands().last() != Some(&Command::Create) {
        let r = cell.execute(&Command::Create);
        report(Step::AddedImage {
            before: false,
            result: &r,
        });
        if let Err(e) = r {
            out.failure = Some((
                program.statements.len(),
                0,
                CellError(format!("final image: {e}")),
            ));
        }
    }
    if out.failure.is_none() {
        out.final_gauss_code = cell.frame().map(|f| f.graph.gauss_code());
    }
    out
}
