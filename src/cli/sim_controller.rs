//! `knotwork sim-controller`: the simulated PUMA controller alone (arm only, no rope) on a
//! pseudo-terminal. Prints the device path, then serves until stdin closes (or, with
//! `--forever`, until killed), so another `knotwork` or a terminal program can talk to it.

use super::CliError;
use crate::robot::controller::{ControllerOptions, NullCell, SimController};
use std::io::{Read, Write};

#[derive(clap::Args, Debug)]
pub struct SimControllerArgs {
    /// Wall seconds per simulated second (0 = motions finish at once; 1 = real time).
    #[arg(long, default_value_t = 0.0)]
    pub time_scale: f64,
    /// Ignore stdin; serve until killed.
    #[arg(long)]
    pub forever: bool,
}

pub fn run(a: SimControllerArgs) -> Result<(), CliError> {
    if !(a.time_scale >= 0.0 && a.time_scale.is_finite()) {
        return Err(CliError::rejected(
            "--time-scale must be a finite number ≥ 0",
        ));
    }
    let options = ControllerOptions {
        time_scale: a.time_scale,
        ..ControllerOptions::default()
    };
    let handle = SimController::new(NullCell, options)
        .spawn()
        .map_err(|e| CliError::io(format!("cannot open a pseudo-terminal: {e}")))?;
    println!("{}", handle.device_path());
    std::io::stdout()
        .flush()
        .map_err(|e| CliError::io(e.to_string()))?;
    if a.forever {
        loop {
            std::thread::park();
        }
    }
    // Serve until stdin reaches end of file.
    let mut sink = [0u8; 256];
    let mut stdin = std::io::stdin();
    while let Ok(n) = stdin.read(&mut sink) {
        if n == 0 {
            break;
        }
    }
    handle
        .stop()
        .map(|_| ())
        .map_err(|e| CliError::io(format!("controller: {e}")))
}
