//! The thread that owns the work cell. Commands on the serial line take seconds (`DO` returns
//! only when the motion ends), so the window talks to the cell through channels and never
//! waits on it: the UI sends a [`Request`], keeps drawing ("running…"), and picks up the
//! [`Reply`] on a later frame. A panic inside a cell is caught and reported as an error, so a
//! faulty cell cannot take the window down with it.

use crate::cell::{CellError, Executed, Frame, Preview, Workcell};
use crate::lang::parametric::Command;
use crate::motion::Held;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Makes a work cell: the simulated cell or a serial port. Runs on the worker thread, since
/// opening a port or starting a simulation may take a while.
pub type Connector = Box<dyn FnOnce() -> Result<Box<dyn Workcell>, CellError> + Send>;

/// What the UI asks of the cell.
pub enum Request {
    Connect(Connector),
    Disconnect,
    Execute(Command),
    Preview(Command),
    Where,
}

/// The cell's state as the UI mirrors it after every reply.
#[derive(Clone, Debug, Default)]
pub struct CellState {
    pub description: Option<String>,
    pub frame: Option<Frame>,
    pub held: Option<Held>,
    pub transcript: Vec<String>,
}

/// What came back. Replies are few (one per request), so their size does not matter.
#[allow(clippy::large_enum_variant)]
pub enum Reply {
    Connected(CellState),
    ConnectFailed(CellError),
    Disconnected,
    Executed {
        command: Command,
        result: Result<Executed, CellError>,
        state: CellState,
    },
    Previewed {
        command: Command,
        result: Result<Preview, CellError>,
    },
    Where(Result<String, CellError>),
}

/// The UI's handle on the worker thread.
pub struct Worker {
    tx: Option<Sender<Request>>,
    rx: Receiver<Reply>,
    in_flight: usize,
    thread: Option<JoinHandle<()>>,
}

fn state_of(cell: &dyn Workcell) -> CellState {
    CellState {
        description: Some(cell.describe()),
        frame: cell.frame().cloned(),
        held: cell.held(),
        transcript: cell.transcript(),
    }
}

fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T, CellError>) -> Result<T, CellError> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(_) => Err(CellError(format!(
            "the cell failed inside `{what}` (an internal error); disconnect and connect again"
        ))),
    }
}

fn serve(rx: Receiver<Request>, tx: Sender<Reply>, wake: Box<dyn Fn() + Send>) {
    let mut cell: Option<Box<dyn Workcell>> = None;
    let not_connected = || CellError("no cell is connected; connect one first".to_string());
    for req in rx {
        let reply = match req {
            Request::Connect(connector) => {
                cell = None;
                match guarded("connect", connector) {
                    Ok(c) => {
                        let state = state_of(&*c);
                        cell = Some(c);
                        Reply::Connected(state)
                    }
                    Err(e) => Reply::ConnectFailed(e),
                }
            }
            Request::Disconnect => {
                cell = None;
                Reply::Disconnected
            }
            Request::Execute(command) => match cell.as_mut() {
                Some(c) => {
                    let result = guarded(command.keyword(), || c.execute(&command));
                    Reply::Executed {
                        command,
                        result,
                        state: state_of(&**c),
                    }
                }
                None => Reply::Executed {
                    command,
                    result: Err(not_connected()),
                    state: CellState::default(),
                },
            },
            Request::Preview(command) => {
                let result = match cell.as_mut() {
                    Some(c) => guarded("preview", || c.preview(&command)),
                    None => Err(not_connected()),
                };
                Reply::Previewed { command, result }
            }
            Request::Where => Reply::Where(match cell.as_mut() {
                Some(c) => guarded("WHERE", || c.where_is()),
                None => Err(not_connected()),
            }),
        };
        if tx.send(reply).is_err() {
            break;
        }
        wake();
    }
}

impl Worker {
    /// Starts the thread; `wake` is called after every reply (the app passes
    /// `ctx.request_repaint`, so a reply is drawn at once even when the mouse is still).
    pub fn spawn(wake: Box<dyn Fn() + Send>) -> Worker {
        let (req_tx, req_rx) = channel();
        let (rep_tx, rep_rx) = channel();
        let thread = std::thread::Builder::new()
            .name("knotwork-cell".into())
            .spawn(move || serve(req_rx, rep_tx, wake))
            .ok();
        Worker {
            tx: thread.as_ref().map(|_| req_tx),
            rx: rep_rx,
            in_flight: 0,
            thread,
        }
    }

    /// Sends a request; false if the worker is gone.
    pub fn send(&mut self, req: Request) -> bool {
        match &self.tx {
            Some(tx) if tx.send(req).is_ok() => {
                self.in_flight += 1;
                true
            }
            _ => false,
        }
    }

    /// Requests sent and not yet answered.
    pub fn in_flight(&self) -> usize {
        self.in_flight
    }

    /// The next reply, if one is ready.
    pub fn try_recv(&mut self) -> Option<Reply> {
        match self.rx.try_recv() {
            Ok(r) => {
                self.in_flight = self.in_flight.saturating_sub(1);
                Some(r)
            }
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => {
                self.in_flight = 0;
                None
            }
        }
    }

    /// Blocks for the next reply up to `timeout` (tests and `--screenshot` use it).
    pub fn recv_timeout(&mut self, timeout: Duration) -> Option<Reply> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(r) = self.try_recv() {
                return Some(r);
            }
            if self.in_flight == 0 || Instant::now() >= deadline {
                return None;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // Closing the channel ends the thread's loop; a command still on the line finishes
        // first, so we do not join (the window may close while the arm completes a move).
        self.tx = None;
        drop(self.thread.take());
    }
}
