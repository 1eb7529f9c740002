//! `knotwork gui`: the workbench window (paper §5). With no cell wired into this build the
//! window opens with none connected and says so; the lead plugs the simulated cell and the
//! serial client in through [`connectors`].

use super::CliError;
use crate::gui::{Connector, Connectors, GuiOptions};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct GuiArgs {
    /// Connect to the arm's controller on this serial device instead of the simulated cell.
    #[arg(long)]
    pub port: Option<String>,
    /// Serial speed.
    #[arg(long, default_value_t = 9600)]
    pub baud: u32,
    /// Show this image before the first create (no contours).
    #[arg(long)]
    pub image: Option<PathBuf>,
    /// Open this program (.knot) in the editor.
    #[arg(long)]
    pub program: Option<PathBuf>,
    /// Record the session in this folder (e.g. sessions/fig8).
    #[arg(long)]
    pub session: Option<PathBuf>,
    /// Render the window, save it as a PNG here and exit.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
}

impl Default for GuiArgs {
    fn default() -> Self {
        GuiArgs {
            port: None,
            baud: 9600,
            image: None,
            program: None,
            session: None,
            screenshot: None,
        }
    }
}

/// The cells this build can make. Both are `None` until the simulated cell and the serial
/// client implement `Workcell`; the panel then offers them.
fn connectors() -> Connectors {
    Connectors::default()
}

pub fn run(args: GuiArgs) -> Result<(), CliError> {
    if args.baud == 0 {
        return Err(CliError::io("--baud must be a positive number, e.g. 9600"));
    }
    let connectors = connectors();
    let initial: Option<Connector> = match &args.port {
        Some(port) => match &connectors.serial {
            Some(f) => Some(f(port, args.baud)),
            None => {
                return Err(CliError::io(format!(
                    "this build cannot drive a serial cell yet, so {port} was not opened"
                )));
            }
        },
        None => connectors.simulated.as_ref().map(|f| f()),
    };
    crate::gui::run(GuiOptions {
        initial,
        connectors,
        image: args.image,
        program: args.program,
        session: args.session,
        screenshot: args.screenshot,
        setup: None,
    })
    .map_err(CliError::io)
}
