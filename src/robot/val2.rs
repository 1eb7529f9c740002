//! The VAL II dialect we speak, in one module: every line the host sends, every reply the
//! controller prints, both directions (the simulated controller formats replies and parses
//! commands with the same code, so the two ends cannot drift apart). A site whose controller
//! differs changes this file only.
//!
//! # Lines
//! * Host → controller: one command, ASCII, terminated by CR (`\r`), e.g. `SPEED 50\r`.
//! * Controller → host: the echo of the command line, then zero or more output lines, each
//!   terminated by CR LF, then the prompt `.` with no terminator. `DO …` prints its prompt only
//!   after the motion has ended. No output line ever begins with `.` (numbers always have a
//!   leading digit), so a `.` at the start of a line is always the prompt.
//! * Errors are one line between asterisks, e.g. `*Location out of range*`, before the prompt.
//!
//! # Numbers
//! Fixed point with exactly two decimals (`{:.2}`: 0.01 mm, 0.01°), no exponent, no `+`, and
//! negative zero printed as `0.00`. Arguments are separated by `,` with no spaces:
//! `DO MOVE TRANS(452.10,-150.05,1103.60,0.00,90.00,0.00)`. `SPEED` takes an integer percent
//! 1–100: `SPEED 50`. The controller also accepts spaces, any decimals and lower case.
//!
//! # Locations
//! `TRANS(x,y,z,o,a,t)`: the pose of the controller's tool in the robot base frame (DH frame 0),
//! x, y, z in mm and o, a, t in degrees, Z-Y-Z Euler angles: R = Rz(o)·Ry(a)·Rz(t), so the tool's
//! approach axis (z) is (cos o sin a, sin o sin a, cos a). We report a ∈ [0, 180] and o, t in
//! (−180, 180]; at a = 0 or 180 (approach straight up or down) o = 0 and all the yaw is in t.
//! `#PPOINT(j1,…,j6)`: joint angles in degrees in our DH convention (`robot::kinematics`).
//!
//! # WHERE
//! After the echo, five lines and the prompt; every field right-aligned in 10 columns:
//! ```text
//!          X         Y         Z         O         A         T
//!     452.10   -150.05   1103.60      0.00      0.00      0.00
//!         J1        J2        J3        J4        J5        J6
//!       0.00      0.00      0.00      0.00      0.00      0.00
//! HAND OPEN
//! ```
//! (`HAND CLOSED` when closed.)
//!
//! # Errors the controller prints
//! `*Location out of range*` (no solution in the current configuration, or a point of a
//! straight line out of reach), `*Joint N limit stop*` (the solution needs joint N beyond its
//! limit), `*Straight-line motion can't alter configuration*` (MOVES with a RIGHTY/… setting the
//! arm is not in), `*Invalid argument*`, `*Unknown command*`.

use super::kinematics::{Arm, Config, Elbow, Joints, Puma560, Wrist};
use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::fmt;

/// What terminates a host line.
pub const HOST_EOL: &str = "\r";
/// What terminates a controller output line.
pub const CONTROLLER_EOL: &str = "\r\n";
/// The prompt the controller prints when it is ready for the next command.
pub const PROMPT: &str = ".";

/// Formats a number the one way the line uses: two decimals, no negative zero.
pub fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    if s == "-0.00" { "0.00".to_string() } else { s }
}

/// A VAL location: tool pose in the robot base frame, mm and degrees (Z-Y-Z o, a, t).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trans {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub o: f64,
    pub a: f64,
    pub t: f64,
}

impl Trans {
    /// From a pose in metres (robot base frame).
    pub fn from_pose(pose: &Isometry3<f64>) -> Trans {
        let p = pose.translation.vector * 1000.0;
        let r = pose.rotation.to_rotation_matrix();
        let m = r.matrix();
        let sa = m[(0, 2)].hypot(m[(1, 2)]);
        let a = sa.atan2(m[(2, 2)]);
        let (o, t) = if sa > 1e-9 {
            (m[(1, 2)].atan2(m[(0, 2)]), m[(2, 1)].atan2(-m[(2, 0)]))
        } else if m[(2, 2)] > 0.0 {
            (0.0, m[(1, 0)].atan2(m[(0, 0)]))
        } else {
            (0.0, m[(1, 0)].atan2(m[(1, 1)]))
        };
        Trans {
            x: p.x,
            y: p.y,
            z: p.z,
            o: o.to_degrees(),
            a: a.to_degrees(),
            t: t.to_degrees(),
        }
    }

    /// To a pose in metres (robot base frame).
    pub fn to_pose(&self) -> Isometry3<f64> {
        let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.o.to_radians())
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), self.a.to_radians())
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.t.to_radians());
        Isometry3::from_parts(
            Translation3::new(self.x / 1000.0, self.y / 1000.0, self.z / 1000.0),
            rot,
        )
    }

    /// The location that puts `robot`'s tool at `pose` (table frame): the controller's TRANS
    /// is in the robot base frame and refers to the same tool.
    pub fn from_table_pose(robot: &Puma560, pose: &Isometry3<f64>) -> Trans {
        Trans::from_pose(&(robot.base.inverse() * pose))
    }

    /// The tool pose in the table frame for this location.
    pub fn to_table_pose(&self, robot: &Puma560) -> Isometry3<f64> {
        robot.base * self.to_pose()
    }

    /// The rotation alone.
    pub fn rotation(&self) -> Rotation3<f64> {
        self.to_pose().rotation.to_rotation_matrix()
    }

    fn args(&self) -> String {
        [self.x, self.y, self.z, self.o, self.a, self.t]
            .map(num)
            .join(",")
    }
}

/// A configuration request: VAL's RIGHTY/LEFTY, ABOVE/BELOW, FLIP/NOFLIP.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ConfigFlag {
    Righty,
    Lefty,
    Above,
    Below,
    Flip,
    NoFlip,
}

impl ConfigFlag {
    /// The keyword on the line.
    pub fn keyword(self) -> &'static str {
        match self {
            ConfigFlag::Righty => "RIGHTY",
            ConfigFlag::Lefty => "LEFTY",
            ConfigFlag::Above => "ABOVE",
            ConfigFlag::Below => "BELOW",
            ConfigFlag::Flip => "FLIP",
            ConfigFlag::NoFlip => "NOFLIP",
        }
    }

    /// The three requests that select `config`, in arm, elbow, wrist order.
    pub fn for_config(config: Config) -> [ConfigFlag; 3] {
        [
            match config.arm {
                Arm::Righty => ConfigFlag::Righty,
                Arm::Lefty => ConfigFlag::Lefty,
            },
            match config.elbow {
                Elbow::Above => ConfigFlag::Above,
                Elbow::Below => ConfigFlag::Below,
            },
            match config.wrist {
                Wrist::NoFlip => ConfigFlag::NoFlip,
                Wrist::Flip => ConfigFlag::Flip,
            },
        ]
    }

    /// `config` with this request applied.
    pub fn apply(self, mut config: Config) -> Config {
        match self {
            ConfigFlag::Righty => config.arm = Arm::Righty,
            ConfigFlag::Lefty => config.arm = Arm::Lefty,
            ConfigFlag::Above => config.elbow = Elbow::Above,
            ConfigFlag::Below => config.elbow = Elbow::Below,
            ConfigFlag::Flip => config.wrist = Wrist::Flip,
            ConfigFlag::NoFlip => config.wrist = Wrist::NoFlip,
        }
        config
    }
}

/// Every command we send.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ValCommand {
    /// `SPEED n`, percent of full speed, 1–100.
    Speed(u8),
    /// `DO MOVE TRANS(…)`: joint-interpolated motion to a location.
    Move(Trans),
    /// `DO MOVES TRANS(…)`: straight-line motion to a location.
    MoveStraight(Trans),
    /// `DO MOVE #PPOINT(…)`: joint-interpolated motion to joint angles (rad here, deg on the line).
    MoveJoints(Joints),
    /// `DO OPENI`: open the gripper now.
    OpenI,
    /// `DO CLOSEI`: close the gripper now.
    CloseI,
    /// `DO READY`: move to the ready pose (arm straight up, `kinematics::QR`).
    Ready,
    /// `WHERE`: report the tool location, joints and hand.
    Where,
    /// `RIGHTY`, `LEFTY`, `ABOVE`, `BELOW`, `FLIP`, `NOFLIP`.
    Configure(ConfigFlag),
}

impl ValCommand {
    /// The line without its terminator.
    pub fn line(&self) -> String {
        match self {
            ValCommand::Speed(n) => format!("SPEED {n}"),
            ValCommand::Move(t) => format!("DO MOVE TRANS({})", t.args()),
            ValCommand::MoveStraight(t) => format!("DO MOVES TRANS({})", t.args()),
            ValCommand::MoveJoints(q) => format!(
                "DO MOVE #PPOINT({})",
                q.map(|v| num(v.to_degrees())).join(",")
            ),
            ValCommand::OpenI => "DO OPENI".to_string(),
            ValCommand::CloseI => "DO CLOSEI".to_string(),
            ValCommand::Ready => "DO READY".to_string(),
            ValCommand::Where => "WHERE".to_string(),
            ValCommand::Configure(f) => f.keyword().to_string(),
        }
    }

    /// The bytes put on the wire: the line and CR.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = self.line().into_bytes();
        b.extend_from_slice(HOST_EOL.as_bytes());
        b
    }

    /// Whether the controller answers only after a motion (so the client waits longer).
    pub fn is_motion(&self) -> bool {
        matches!(
            self,
            ValCommand::Move(_)
                | ValCommand::MoveStraight(_)
                | ValCommand::MoveJoints(_)
                | ValCommand::Ready
                | ValCommand::OpenI
                | ValCommand::CloseI
        )
    }

    /// Parses a host line (controller side). Lenient: case, spaces and decimals are free, a
    /// bare `RIGHTY` and `DO RIGHTY` are both accepted. `Ok(None)` for an empty line.
    pub fn parse(line: &str) -> Result<Option<ValCommand>, ControllerError> {
        let upper = line.trim().to_ascii_uppercase();
        if upper.is_empty() {
            return Ok(None);
        }
        let (verb, rest) = split_word(&upper);
        let (verb, rest) = if verb == "DO" {
            split_word(rest)
        } else {
            (verb, rest)
        };
        let cmd = match verb {
            "SPEED" => {
                let v: f64 = rest
                    .trim()
                    .parse()
                    .map_err(|_| ControllerError::InvalidArgument)?;
                if !((1.0..=100.0).contains(&v) && v.fract() == 0.0) {
                    return Err(ControllerError::InvalidArgument);
                }
                ValCommand::Speed(v as u8)
            }
            "MOVE" | "MOVES" => {
                let rest = rest.trim();
                if let Some(args) = call_args(rest, "TRANS") {
                    let v = numbers::<6>(args)?;
                    let t = Trans {
                        x: v[0],
                        y: v[1],
                        z: v[2],
                        o: v[3],
                        a: v[4],
                        t: v[5],
                    };
                    if verb == "MOVE" {
                        ValCommand::Move(t)
                    } else {
                        ValCommand::MoveStraight(t)
                    }
                } else if let Some(args) = call_args(rest, "#PPOINT") {
                    if verb == "MOVES" {
                        return Err(ControllerError::InvalidArgument);
                    }
                    ValCommand::MoveJoints(numbers::<6>(args)?.map(f64::to_radians))
                } else {
                    return Err(ControllerError::InvalidArgument);
                }
            }
            "OPENI" | "CLOSEI" | "READY" | "WHERE" if !rest.trim().is_empty() => {
                return Err(ControllerError::InvalidArgument);
            }
            "OPENI" => ValCommand::OpenI,
            "CLOSEI" => ValCommand::CloseI,
            "READY" => ValCommand::Ready,
            "WHERE" => ValCommand::Where,
            kw => {
                let flag = [
                    ConfigFlag::Righty,
                    ConfigFlag::Lefty,
                    ConfigFlag::Above,
                    ConfigFlag::Below,
                    ConfigFlag::Flip,
                    ConfigFlag::NoFlip,
                ]
                .into_iter()
                .find(|f| f.keyword() == kw)
                .ok_or(ControllerError::UnknownCommand)?;
                if !rest.trim().is_empty() {
                    return Err(ControllerError::InvalidArgument);
                }
                ValCommand::Configure(flag)
            }
        };
        Ok(Some(cmd))
    }
}

impl fmt::Display for ValCommand {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.line())
    }
}

fn split_word(s: &str) -> (&str, &str) {
    let s = s.trim_start();
    match s.find(|c: char| c.is_whitespace()) {
        Some(i) => (&s[..i], &s[i..]),
        None => (s, ""),
    }
}

/// `NAME(args)` → `args`.
fn call_args<'a>(s: &'a str, name: &str) -> Option<&'a str> {
    let rest = s.strip_prefix(name)?.trim_start();
    let inner = rest.strip_prefix('(')?.trim_end().strip_suffix(')')?;
    Some(inner)
}

fn numbers<const N: usize>(args: &str) -> Result<[f64; N], ControllerError> {
    let mut out = [0.0; N];
    let parts: Vec<&str> = args.split(',').collect();
    if parts.len() != N {
        return Err(ControllerError::InvalidArgument);
    }
    for (o, p) in out.iter_mut().zip(parts) {
        let v: f64 = p
            .trim()
            .parse()
            .map_err(|_| ControllerError::InvalidArgument)?;
        if !v.is_finite() {
            return Err(ControllerError::InvalidArgument);
        }
        *o = v;
    }
    Ok(out)
}

/// An error the controller printed (the text between the asterisks, typed).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, thiserror::Error)]
pub enum ControllerError {
    #[error("location out of range")]
    LocationOutOfRange,
    /// Joint number 1–6.
    #[error("joint {0} limit stop")]
    JointLimit(u8),
    #[error("straight-line motion can't alter configuration")]
    StraightLineConfig,
    #[error("invalid argument")]
    InvalidArgument,
    #[error("unknown command")]
    UnknownCommand,
    /// Any other message, verbatim.
    #[error("controller error: {0}")]
    Other(String),
}

impl ControllerError {
    /// The message as the controller prints it, without asterisks.
    pub fn message(&self) -> String {
        match self {
            ControllerError::LocationOutOfRange => "Location out of range".into(),
            ControllerError::JointLimit(j) => format!("Joint {j} limit stop"),
            ControllerError::StraightLineConfig => {
                "Straight-line motion can't alter configuration".into()
            }
            ControllerError::InvalidArgument => "Invalid argument".into(),
            ControllerError::UnknownCommand => "Unknown command".into(),
            ControllerError::Other(s) => s.clone(),
        }
    }

    /// The full output line, without terminator: `*Location out of range*`.
    pub fn line(&self) -> String {
        format!("*{}*", self.message())
    }

    /// Types a message (the text between the asterisks).
    pub fn from_message(text: &str) -> ControllerError {
        let t = text.trim();
        for e in [
            ControllerError::LocationOutOfRange,
            ControllerError::StraightLineConfig,
            ControllerError::InvalidArgument,
            ControllerError::UnknownCommand,
        ] {
            if e.message().eq_ignore_ascii_case(t) {
                return e;
            }
        }
        if let Some(j) = t
            .strip_prefix("Joint ")
            .and_then(|r| r.strip_suffix(" limit stop"))
            .and_then(|n| n.trim().parse::<u8>().ok())
        {
            return ControllerError::JointLimit(j);
        }
        ControllerError::Other(t.to_string())
    }
}

/// The gripper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Hand {
    Open,
    Closed,
}

/// What `WHERE` reports.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WhereReport {
    pub location: Trans,
    /// Joint angles in degrees, as printed.
    pub joints_deg: [f64; 6],
    pub hand: Hand,
}

impl WhereReport {
    /// Joint angles in radians.
    pub fn joints(&self) -> Joints {
        self.joints_deg.map(f64::to_radians)
    }

    /// The five output lines (each without terminator), exactly as the controller prints them.
    pub fn lines(&self) -> [String; 5] {
        let row = |cells: [String; 6]| cells.map(|c| format!("{c:>10}")).concat();
        let l = &self.location;
        [
            row(["X", "Y", "Z", "O", "A", "T"].map(String::from)),
            row([l.x, l.y, l.z, l.o, l.a, l.t].map(num)),
            row(["J1", "J2", "J3", "J4", "J5", "J6"].map(String::from)),
            row(self.joints_deg.map(num)),
            match self.hand {
                Hand::Open => "HAND OPEN".to_string(),
                Hand::Closed => "HAND CLOSED".to_string(),
            },
        ]
    }

    /// Parses the five lines (whitespace between fields is free).
    pub fn parse(lines: &[&str]) -> Result<WhereReport, ReplyError> {
        let bad = |why: &str| ReplyError::MalformedWhere(why.to_string());
        if lines.len() != 5 {
            return Err(bad(&format!("expected 5 lines, got {}", lines.len())));
        }
        let words = |l: &str| l.split_whitespace().map(str::to_string).collect::<Vec<_>>();
        if words(lines[0]) != ["X", "Y", "Z", "O", "A", "T"] {
            return Err(bad("first line is not the X Y Z O A T header"));
        }
        if words(lines[2]) != ["J1", "J2", "J3", "J4", "J5", "J6"] {
            return Err(bad("third line is not the J1 … J6 header"));
        }
        let six = |l: &str, what: &str| -> Result<[f64; 6], ReplyError> {
            let v: Vec<f64> = l
                .split_whitespace()
                .map(|w| w.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| bad(&format!("{what} line has a non-number: `{l}`")))?;
            <[f64; 6]>::try_from(v).map_err(|_| bad(&format!("{what} line needs 6 numbers: `{l}`")))
        };
        let p = six(lines[1], "location")?;
        let joints_deg = six(lines[3], "joint")?;
        let hand = match words(lines[4]).as_slice() {
            [h, s] if h == "HAND" && s == "OPEN" => Hand::Open,
            [h, s] if h == "HAND" && s == "CLOSED" => Hand::Closed,
            _ => return Err(bad(&format!("bad hand line `{}`", lines[4]))),
        };
        Ok(WhereReport {
            location: Trans {
                x: p[0],
                y: p[1],
                z: p[2],
                o: p[3],
                a: p[4],
                t: p[5],
            },
            joints_deg,
            hand,
        })
    }
}

/// A successful answer.
#[derive(Clone, Debug, PartialEq)]
pub enum Reply {
    /// Echo and prompt, nothing else: the command (and its motion) is done.
    Done,
    Where(WhereReport),
}

/// A reply that does not follow the dialect.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReplyError {
    #[error("echo `{got}` does not match the command `{expected}`")]
    EchoMismatch { expected: String, got: String },
    #[error("unexpected output `{line}`")]
    Garbage { line: String },
    #[error("reply does not end in the prompt")]
    MissingPrompt,
    #[error("malformed WHERE report: {0}")]
    MalformedWhere(String),
}

/// Whether `raw` (everything received since the command was sent) is a complete reply: it ends
/// with the prompt at the start of a line.
pub fn reply_complete(raw: &str) -> bool {
    raw == PROMPT || raw.ends_with(&format!("\n{PROMPT}"))
}

/// Parses everything received after sending `sent` (the line without CR), up to and including
/// the prompt. `Ok(Err(e))` is a well-formed controller error; the outer `Err` is a reply that
/// breaks the dialect (bad echo, garbage, no prompt).
pub fn parse_reply(
    sent: &ValCommand,
    raw: &str,
) -> Result<Result<Reply, ControllerError>, ReplyError> {
    parse_reply_line(&sent.line(), matches!(sent, ValCommand::Where), raw)
}

/// [`parse_reply`] for a raw line (the empty line used to synchronise, or a typed line).
pub fn parse_reply_line(
    sent: &str,
    expect_where: bool,
    raw: &str,
) -> Result<Result<Reply, ControllerError>, ReplyError> {
    if !reply_complete(raw) {
        return Err(ReplyError::MissingPrompt);
    }
    let body = &raw[..raw.len() - PROMPT.len()];
    // Output lines end in CR LF; accept a bare LF too.
    let lines: Vec<&str> = body
        .split('\n')
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .collect();
    // `body` ends with "\n" (or is empty), so the last piece is empty.
    let lines = &lines[..lines.len().saturating_sub(1)];
    let Some((echo, rest)) = lines.split_first() else {
        return Err(ReplyError::EchoMismatch {
            expected: sent.to_string(),
            got: String::new(),
        });
    };
    if *echo != sent {
        return Err(ReplyError::EchoMismatch {
            expected: sent.to_string(),
            got: echo.to_string(),
        });
    }
    let rest: Vec<&str> = rest
        .iter()
        .copied()
        .filter(|l| !l.trim().is_empty())
        .collect();
    if rest.len() == 1
        && let Some(err) = error_line(rest[0])
    {
        return Ok(Err(err));
    }
    if expect_where {
        if rest.len() == 5 {
            return WhereReport::parse(&rest).map(|w| Ok(Reply::Where(w)));
        }
        if let Some(l) = rest.first()
            && !l.trim_start().starts_with('X')
        {
            return Err(ReplyError::Garbage {
                line: l.to_string(),
            });
        }
        return Err(ReplyError::MalformedWhere(format!(
            "expected 5 lines, got {}",
            rest.len()
        )));
    }
    match rest.first() {
        None => Ok(Ok(Reply::Done)),
        Some(l) => Err(ReplyError::Garbage {
            line: l.to_string(),
        }),
    }
}

/// A `*message*` line, typed.
fn error_line(line: &str) -> Option<ControllerError> {
    let t = line.trim();
    let inner = t.strip_prefix('*')?.strip_suffix('*')?;
    Some(ControllerError::from_message(inner))
}

/// The whole reply the controller prints for `sent` (line without CR): echo, output lines,
/// prompt. Used by the simulated controller and by tests.
pub fn format_reply(sent: &str, output: &[String]) -> String {
    let mut s = String::new();
    s.push_str(sent);
    s.push_str(CONTROLLER_EOL);
    for l in output {
        s.push_str(l);
        s.push_str(CONTROLLER_EOL);
    }
    s.push_str(PROMPT);
    s
}
