//! The VAL II client: sends one command at a time over a [`BytePort`], waits for the prompt with
//! a deadline, and turns the reply into a typed result. Every byte each way goes into a
//! [`Transcript`] as it happens, so after a fault the transcript shows everything up to it.
//!
//! The same client drives a real PUMA on a serial port and the simulated controller on a pty.

use super::kinematics::{Config, Joints};
use super::port::{BytePort, is_timeout};
use super::val2::{
    self, ConfigFlag, ControllerError, Reply, ReplyError, Trans, ValCommand, WhereReport,
};
use serde::{Deserialize, Serialize};
use std::io;
use std::time::{Duration, Instant};

/// Deadlines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClientOptions {
    /// For commands that answer at once (SPEED, WHERE, RIGHTY, …).
    pub reply_timeout: Duration,
    /// For `DO` commands, which answer only after the motion has ended.
    pub motion_timeout: Duration,
}

impl Default for ClientOptions {
    fn default() -> Self {
        ClientOptions {
            reply_timeout: Duration::from_secs(2),
            motion_timeout: Duration::from_secs(120),
        }
    }
}

/// Who wrote a transcript entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Bytes the host sent.
    Host,
    /// Bytes the controller sent, one entry per read.
    Controller,
    /// The client's own note (a timeout, a fault).
    Note,
}

/// One entry: time since the client started, direction, text (lossy UTF-8).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TranscriptEntry {
    pub t_s: f64,
    pub dir: Direction,
    pub text: String,
}

/// Everything that crossed the line, in order (goes into `session.json`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transcript {
    pub entries: Vec<TranscriptEntry>,
}

impl Transcript {
    /// All controller bytes concatenated.
    pub fn received(&self) -> String {
        self.joined(Direction::Controller)
    }

    /// All host bytes concatenated.
    pub fn sent(&self) -> String {
        self.joined(Direction::Host)
    }

    fn joined(&self, dir: Direction) -> String {
        self.entries
            .iter()
            .filter(|e| e.dir == dir)
            .map(|e| e.text.as_str())
            .collect()
    }

    /// A readable dump: one line per entry, `>` host, `<` controller, `!` note, with CR and LF
    /// shown as `\r` and `\n`.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        for e in &self.entries {
            let mark = match e.dir {
                Direction::Host => '>',
                Direction::Controller => '<',
                Direction::Note => '!',
            };
            let text = e.text.replace('\r', "\\r").replace('\n', "\\n");
            s.push_str(&format!("{:10.3} {mark} {text}\n", e.t_s));
        }
        s
    }
}

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// The controller refused the command (`*…*`).
    #[error("`{command}`: the controller said: {error}")]
    Controller {
        command: String,
        error: ControllerError,
    },
    /// No complete reply before the deadline; `received` is what did arrive.
    #[error("`{command}`: no reply within {after:?} (received {received:?})")]
    Timeout {
        command: String,
        after: Duration,
        received: String,
    },
    /// A reply that breaks the dialect: garbage, a wrong echo, a malformed WHERE.
    #[error("`{command}`: {error}")]
    BadReply { command: String, error: ReplyError },
    /// The port failed or closed.
    #[error("`{command}`: port error: {source}")]
    Io {
        command: String,
        #[source]
        source: io::Error,
    },
}

/// The client. Not thread-safe by design: one command in flight at a time, as VAL wants.
pub struct ValClient<P: BytePort> {
    port: P,
    options: ClientOptions,
    transcript: Transcript,
    start: Instant,
}

impl<P: BytePort> ValClient<P> {
    pub fn new(port: P, options: ClientOptions) -> Self {
        ValClient {
            port,
            options,
            transcript: Transcript::default(),
            start: Instant::now(),
        }
    }

    /// Everything sent and received so far.
    pub fn transcript(&self) -> &Transcript {
        &self.transcript
    }

    /// Gives the port back (e.g. to close it) with the transcript.
    pub fn into_parts(self) -> (P, Transcript) {
        (self.port, self.transcript)
    }

    /// Sends an empty line and waits for the prompt: checks the controller is there and at its
    /// monitor prompt before the first real command.
    pub fn sync(&mut self) -> Result<(), ClientError> {
        let timeout = self.options.reply_timeout;
        self.exchange("", false, timeout).map(|_| ())
    }

    /// Sends one command and waits for its reply. A controller error becomes
    /// [`ClientError::Controller`].
    pub fn execute(&mut self, cmd: &ValCommand) -> Result<Reply, ClientError> {
        let timeout = if cmd.is_motion() {
            self.options.motion_timeout
        } else {
            self.options.reply_timeout
        };
        self.exchange(&cmd.line(), matches!(cmd, ValCommand::Where), timeout)
    }

    /// `SPEED n` (percent, 1–100; anything else is refused by the controller).
    pub fn speed(&mut self, percent: u8) -> Result<(), ClientError> {
        self.execute(&ValCommand::Speed(percent)).map(|_| ())
    }

    /// `DO MOVE TRANS(…)`: joint-interpolated motion; returns when the motion has ended.
    pub fn move_to(&mut self, location: &Trans) -> Result<(), ClientError> {
        self.execute(&ValCommand::Move(*location)).map(|_| ())
    }

    /// `DO MOVES TRANS(…)`: straight-line motion; returns when the motion has ended.
    pub fn move_straight(&mut self, location: &Trans) -> Result<(), ClientError> {
        self.execute(&ValCommand::MoveStraight(*location))
            .map(|_| ())
    }

    /// `DO MOVE #PPOINT(…)` with joints in radians.
    pub fn move_joints(&mut self, joints: &Joints) -> Result<(), ClientError> {
        self.execute(&ValCommand::MoveJoints(*joints)).map(|_| ())
    }

    /// `DO OPENI`.
    pub fn open_gripper(&mut self) -> Result<(), ClientError> {
        self.execute(&ValCommand::OpenI).map(|_| ())
    }

    /// `DO CLOSEI`.
    pub fn close_gripper(&mut self) -> Result<(), ClientError> {
        self.execute(&ValCommand::CloseI).map(|_| ())
    }

    /// `DO READY`.
    pub fn ready(&mut self) -> Result<(), ClientError> {
        self.execute(&ValCommand::Ready).map(|_| ())
    }

    /// `WHERE`.
    pub fn where_is(&mut self) -> Result<WhereReport, ClientError> {
        match self.execute(&ValCommand::Where)? {
            Reply::Where(w) => Ok(w),
            Reply::Done => Err(ClientError::BadReply {
                command: ValCommand::Where.line(),
                error: ReplyError::MalformedWhere("no report".into()),
            }),
        }
    }

    /// Sends the three requests (RIGHTY/LEFTY, ABOVE/BELOW, FLIP/NOFLIP) that select `config`
    /// for the following motions.
    pub fn set_config(&mut self, config: Config) -> Result<(), ClientError> {
        for f in ConfigFlag::for_config(config) {
            self.execute(&ValCommand::Configure(f))?;
        }
        Ok(())
    }

    fn note(&mut self, text: String) {
        let t_s = self.start.elapsed().as_secs_f64();
        self.transcript.entries.push(TranscriptEntry {
            t_s,
            dir: Direction::Note,
            text,
        });
    }

    fn log(&mut self, dir: Direction, bytes: &[u8]) {
        let t_s = self.start.elapsed().as_secs_f64();
        self.transcript.entries.push(TranscriptEntry {
            t_s,
            dir,
            text: String::from_utf8_lossy(bytes).into_owned(),
        });
    }

    /// Discards (but records) bytes left over from an earlier fault, so they are not taken as
    /// this command's echo.
    fn drain(&mut self) {
        if self
            .port
            .set_read_timeout(Duration::from_millis(1))
            .is_err()
        {
            return;
        }
        let mut buf = [0u8; 256];
        while let Ok(n) = self.port.read(&mut buf) {
            if n == 0 {
                break;
            }
            self.log(Direction::Controller, &buf[..n]);
        }
    }

    fn exchange(
        &mut self,
        line: &str,
        expect_where: bool,
        timeout: Duration,
    ) -> Result<Reply, ClientError> {
        let io_err = |source: io::Error| ClientError::Io {
            command: line.to_string(),
            source,
        };
        self.drain();
        let mut bytes = line.as_bytes().to_vec();
        bytes.extend_from_slice(val2::HOST_EOL.as_bytes());
        self.log(Direction::Host, &bytes);
        if let Err(e) = self.port.write_all(&bytes).and_then(|_| self.port.flush()) {
            self.note(format!("write failed: {e}"));
            return Err(io_err(e));
        }

        let deadline = Instant::now() + timeout;
        let mut raw: Vec<u8> = Vec::new();
        let mut buf = [0u8; 512];
        loop {
            let text = String::from_utf8_lossy(&raw);
            if val2::reply_complete(&text) {
                break;
            }
            let now = Instant::now();
            if now >= deadline {
                let received = text.into_owned();
                self.note(format!("timeout after {timeout:?} waiting for `{line}`"));
                return Err(ClientError::Timeout {
                    command: line.to_string(),
                    after: timeout,
                    received,
                });
            }
            let slice = (deadline - now).min(Duration::from_millis(50));
            self.port.set_read_timeout(slice).map_err(io_err)?;
            match self.port.read(&mut buf) {
                Ok(0) => std::thread::sleep(Duration::from_millis(5)),
                Ok(n) => {
                    self.log(Direction::Controller, &buf[..n]);
                    raw.extend_from_slice(&buf[..n]);
                }
                Err(e) if is_timeout(&e) => {}
                Err(e) => {
                    self.note(format!("read failed: {e}"));
                    return Err(io_err(e));
                }
            }
        }
        let text = String::from_utf8_lossy(&raw).into_owned();
        match val2::parse_reply_line(line, expect_where, &text) {
            Ok(Ok(reply)) => Ok(reply),
            Ok(Err(error)) => Err(ClientError::Controller {
                command: line.to_string(),
                error,
            }),
            Err(error) => {
                self.note(format!("bad reply to `{line}`: {error}"));
                Err(ClientError::BadReply {
                    command: line.to_string(),
                    error,
                })
            }
        }
    }
}
