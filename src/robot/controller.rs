//! The simulated PUMA controller: serves the [`val2`] dialect on one end of a pseudo-terminal so
//! the host drives it with the very client it uses for a real arm.
//!
//! It keeps the arm's joints, hand, SPEED and RIGHTY/ABOVE/FLIP settings; solves IK in the
//! current settings (choosing joint 6's turn nearest where the arm is); prints range and limit
//! errors as a controller would; runs each motion in simulated time (optionally slowed to wall
//! time) and hands it to a [`Cell`] — the rope world, or [`NullCell`] for the arm alone — before
//! printing the prompt, so the host's `DO` returns only after the motion is done.
//!
//! Motion timing at SPEED 100: joint-interpolated motions run every joint at constant speed and
//! take `max_i |Δq_i| / v_i` (v = [`ControllerOptions::joint_speed`]); straight lines take the
//! longer of distance / linear speed and rotation / angular speed. SPEED n scales both by n/100.

use super::kinematics::{Config, IkError, Joints, Puma560, QR, unwrap_toward};
use super::port::{BytePort, is_timeout, pty_pair};
use super::val2::{self, ControllerError, Hand, Trans, ValCommand, WhereReport};
use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};
use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

/// How the arm moved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MotionKind {
    /// Joints interpolated linearly (MOVE, READY, #PPOINT).
    Joint,
    /// Tool moved along a straight line with its rotation slerped (MOVES).
    Straight,
}

/// One motion as the cell sees it: the joint path, its timing, and the tool pose (table frame)
/// anywhere along it. The path parameter `s ∈ [0, 1]` grows linearly with time.
pub struct ToolMotion<'a> {
    pub kind: MotionKind,
    /// Simulated time (s) at which the motion starts.
    pub start_s: f64,
    /// How long it takes (s); 0 for a motion to where the arm already is.
    pub duration_s: f64,
    /// Joint vectors evenly spaced in `s` (first = start, last = end), at least two.
    pub waypoints: &'a [Joints],
    robot: &'a Puma560,
}

impl ToolMotion<'_> {
    pub fn from(&self) -> Joints {
        self.waypoints[0]
    }

    pub fn to(&self) -> Joints {
        self.waypoints[self.waypoints.len() - 1]
    }

    /// Joints at path fraction `s` (clamped to [0, 1]).
    pub fn joints_at(&self, s: f64) -> Joints {
        let n = self.waypoints.len() - 1;
        let x = s.clamp(0.0, 1.0) * n as f64;
        let i = (x.floor() as usize).min(n.saturating_sub(1));
        let f = x - i as f64;
        let (a, b) = (self.waypoints[i], self.waypoints[(i + 1).min(n)]);
        std::array::from_fn(|k| a[k] + f * (b[k] - a[k]))
    }

    /// Tool pose in the table frame at path fraction `s`.
    pub fn pose_at(&self, s: f64) -> Isometry3<f64> {
        self.robot.fk(&self.joints_at(s))
    }

    /// Tool pose in the table frame `t` seconds after the motion started.
    pub fn pose_at_time(&self, t: f64) -> Isometry3<f64> {
        let s = if self.duration_s > 0.0 {
            t / self.duration_s
        } else {
            1.0
        };
        self.pose_at(s)
    }

    /// The arm model (with base and tool) the poses come from.
    pub fn robot(&self) -> &Puma560 {
        self.robot
    }
}

/// What the controller drives besides the arm: the simulated world (rope, table, gripper).
/// The controller calls these synchronously and answers the host only after they return, so
/// a cell may take as long as its physics needs.
pub trait Cell: Send {
    /// The arm moves along `motion`; the cell samples the tool pose as finely as it needs.
    fn move_tool(&mut self, motion: &ToolMotion<'_>);
    /// The gripper closes (`close`) or opens with the tool at `tool_pose` (table frame) at
    /// simulated time `time_s`.
    fn gripper(&mut self, close: bool, tool_pose: &Isometry3<f64>, time_s: f64);
    /// Simulated time passes with the arm still (the gripper's own travel time after
    /// [`gripper`](Self::gripper)), so rope physics can settle. Default: nothing.
    fn idle(&mut self, _start_s: f64, _duration_s: f64) {}
}

impl<C: Cell + ?Sized> Cell for Box<C> {
    fn move_tool(&mut self, motion: &ToolMotion<'_>) {
        (**self).move_tool(motion)
    }
    fn gripper(&mut self, close: bool, tool_pose: &Isometry3<f64>, time_s: f64) {
        (**self).gripper(close, tool_pose, time_s)
    }
    fn idle(&mut self, start_s: f64, duration_s: f64) {
        (**self).idle(start_s, duration_s)
    }
}

/// A cell shared with whoever also needs it (e.g. `knotwork run` taking a camera image of the
/// world between commands). A poisoned lock is taken over: the world is still worth showing.
impl<C: Cell> Cell for Arc<Mutex<C>> {
    fn move_tool(&mut self, motion: &ToolMotion<'_>) {
        let mut g = self.lock().unwrap_or_else(|p| p.into_inner());
        g.move_tool(motion)
    }
    fn gripper(&mut self, close: bool, tool_pose: &Isometry3<f64>, time_s: f64) {
        let mut g = self.lock().unwrap_or_else(|p| p.into_inner());
        g.gripper(close, tool_pose, time_s)
    }
    fn idle(&mut self, start_s: f64, duration_s: f64) {
        let mut g = self.lock().unwrap_or_else(|p| p.into_inner());
        g.idle(start_s, duration_s)
    }
}

/// The arm alone: nothing to move.
#[derive(Clone, Copy, Debug, Default)]
pub struct NullCell;

impl Cell for NullCell {
    fn move_tool(&mut self, _motion: &ToolMotion<'_>) {}
    fn gripper(&mut self, _close: bool, _tool_pose: &Isometry3<f64>, _time_s: f64) {}
}

/// What a [`RecordingCell`] saw.
// Events are few and kept for tests and traces; boxing the big variant would only make
// matching on them clumsier.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum CellEvent {
    Motion {
        kind: MotionKind,
        from: Joints,
        to: Joints,
        start_s: f64,
        duration_s: f64,
        start_pose: Isometry3<f64>,
        mid_pose: Isometry3<f64>,
        end_pose: Isometry3<f64>,
    },
    Gripper {
        close: bool,
        pose: Isometry3<f64>,
        time_s: f64,
    },
}

/// A cell that records every event (tests, and a trace for the GUI).
#[derive(Clone, Debug, Default)]
pub struct RecordingCell {
    pub events: Vec<CellEvent>,
}

impl Cell for RecordingCell {
    fn move_tool(&mut self, m: &ToolMotion<'_>) {
        self.events.push(CellEvent::Motion {
            kind: m.kind,
            from: m.from(),
            to: m.to(),
            start_s: m.start_s,
            duration_s: m.duration_s,
            start_pose: m.pose_at(0.0),
            mid_pose: m.pose_at(0.5),
            end_pose: m.pose_at(1.0),
        });
    }
    fn gripper(&mut self, close: bool, pose: &Isometry3<f64>, time_s: f64) {
        self.events.push(CellEvent::Gripper {
            close,
            pose: *pose,
            time_s,
        });
    }
}

/// A deliberate fault, for testing hosts against a misbehaving controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// Answer the first n lines normally, then say nothing at all.
    SilentAfter(usize),
    /// Answer the first n lines normally, then answer each line with its echo, a line of
    /// garbage bytes and the prompt.
    GarbageAfter(usize),
}

/// The bytes a [`Fault::GarbageAfter`] controller prints instead of an answer.
pub const GARBAGE: &[u8] = b"\xff\xfe#@!~\r\n";

/// The controller's settings.
#[derive(Clone, Debug)]
pub struct ControllerOptions {
    /// The arm: base pose in the table frame (used only to tell the cell where the tool is)
    /// and the tool the controller's TRANS locations refer to.
    pub robot: Puma560,
    /// Joints at power-on (rad).
    pub start_joints: Joints,
    /// Joint speeds at SPEED 100 (rad/s).
    pub joint_speed: Joints,
    /// Straight-line tool speed at SPEED 100 (m/s).
    pub linear_speed: f64,
    /// Straight-line tool rotation speed at SPEED 100 (rad/s).
    pub angular_speed: f64,
    /// Simulated time the gripper takes to open or close (s).
    pub gripper_time: f64,
    /// Wall seconds slept per simulated second (0 = as fast as possible).
    pub time_scale: f64,
    pub fault: Option<Fault>,
}

impl Default for ControllerOptions {
    fn default() -> Self {
        ControllerOptions {
            robot: Puma560::bare(),
            start_joints: QR,
            joint_speed: [90.0, 90.0, 90.0, 180.0, 180.0, 240.0].map(f64::to_radians),
            linear_speed: 0.5,
            angular_speed: 180f64.to_radians(),
            gripper_time: 0.2,
            time_scale: 0.0,
            fault: None,
        }
    }
}

/// Straight-line paths are checked at least this finely (m, rad).
const STRAIGHT_STEP_M: f64 = 0.002;
const STRAIGHT_STEP_RAD: f64 = 0.02;
const STRAIGHT_MAX_SAMPLES: usize = 4000;
/// A straight line whose joints jump more than this between samples passes a singularity.
const STRAIGHT_MAX_JOINT_STEP: f64 = 0.2;

/// The simulated controller's state and the cell it drives.
pub struct SimController<C: Cell> {
    options: ControllerOptions,
    cell: C,
    joints: Joints,
    hand: Hand,
    speed: u8,
    config: Config,
    clock_s: f64,
    lines_seen: usize,
}

impl<C: Cell> SimController<C> {
    pub fn new(cell: C, options: ControllerOptions) -> Self {
        SimController {
            joints: options.start_joints,
            options,
            cell,
            hand: Hand::Open,
            speed: 100,
            config: Config::DEFAULT,
            clock_s: 0.0,
            lines_seen: 0,
        }
    }

    pub fn joints(&self) -> Joints {
        self.joints
    }

    pub fn hand(&self) -> Hand {
        self.hand
    }

    pub fn speed(&self) -> u8 {
        self.speed
    }

    /// The RIGHTY/ABOVE/FLIP settings the next MOVE TRANS uses.
    pub fn config(&self) -> Config {
        self.config
    }

    /// Simulated time (s) since power-on.
    pub fn clock_s(&self) -> f64 {
        self.clock_s
    }

    pub fn cell(&self) -> &C {
        &self.cell
    }

    pub fn into_cell(self) -> C {
        self.cell
    }

    /// The tool's location as WHERE reports it (robot base frame).
    pub fn location(&self) -> Trans {
        Trans::from_pose(&(Puma560::fk_flange(&self.joints) * self.options.robot.tool))
    }

    /// Everything the controller prints in answer to one host line (without its terminator):
    /// echo, output, prompt — or nothing when a fault has silenced it.
    pub fn handle_line(&mut self, line: &str) -> Vec<u8> {
        self.lines_seen += 1;
        match self.options.fault {
            Some(Fault::SilentAfter(n)) if self.lines_seen > n => return Vec::new(),
            Some(Fault::GarbageAfter(n)) if self.lines_seen > n => {
                let mut out = format!("{line}{}", val2::CONTROLLER_EOL).into_bytes();
                out.extend_from_slice(GARBAGE);
                out.extend_from_slice(val2::PROMPT.as_bytes());
                return out;
            }
            _ => {}
        }
        let output = match ValCommand::parse(line) {
            Ok(None) => Vec::new(),
            Ok(Some(cmd)) => match self.execute(&cmd) {
                Ok(lines) => lines,
                Err(e) => vec![e.line()],
            },
            Err(e) => vec![e.line()],
        };
        val2::format_reply(line, &output).into_bytes()
    }

    /// Carries out one command; the lines it prints on success.
    pub fn execute(&mut self, cmd: &ValCommand) -> Result<Vec<String>, ControllerError> {
        match cmd {
            ValCommand::Speed(n) => {
                if !(1..=100).contains(n) {
                    return Err(ControllerError::InvalidArgument);
                }
                self.speed = *n;
            }
            ValCommand::Configure(flag) => self.config = flag.apply(self.config),
            ValCommand::Where => {
                let report = WhereReport {
                    location: self.location(),
                    joints_deg: self.joints.map(f64::to_degrees),
                    hand: self.hand,
                };
                return Ok(report.lines().to_vec());
            }
            ValCommand::OpenI | ValCommand::CloseI => {
                let close = matches!(cmd, ValCommand::CloseI);
                let pose = self.options.robot.fk(&self.joints);
                self.cell.gripper(close, &pose, self.clock_s);
                self.hand = if close { Hand::Closed } else { Hand::Open };
                self.cell.idle(self.clock_s, self.options.gripper_time);
                self.pass_time(self.options.gripper_time);
            }
            ValCommand::Ready => self.joint_move(QR)?,
            ValCommand::MoveJoints(q) => self.joint_move(*q)?,
            ValCommand::Move(t) => {
                let target = self.solve(t)?;
                self.joint_move(target)?;
            }
            ValCommand::MoveStraight(t) => self.straight_move(t)?,
        }
        Ok(Vec::new())
    }

    /// IK for a location in the current settings, joint 6 nearest the current joints.
    fn solve(&self, t: &Trans) -> Result<Joints, ControllerError> {
        let robot = &self.options.robot;
        let table_pose = robot.base * t.to_pose();
        let sol = robot
            .ik_config(&table_pose, self.config, Some(&self.joints))
            .map_err(|IkError::OutOfReach| ControllerError::LocationOutOfRange)?;
        if let Some(j) = robot.limits.first_violation(&sol.joints) {
            return Err(ControllerError::JointLimit(j as u8 + 1));
        }
        Ok(sol.joints)
    }

    fn joint_move(&mut self, target: Joints) -> Result<(), ControllerError> {
        if let Some(j) = self.options.robot.limits.first_violation(&target) {
            return Err(ControllerError::JointLimit(j as u8 + 1));
        }
        let scale = self.speed as f64 / 100.0;
        let duration = (0..6)
            .map(|i| (target[i] - self.joints[i]).abs() / (self.options.joint_speed[i] * scale))
            .fold(0.0, f64::max);
        let waypoints = [self.joints, target];
        self.run_motion(MotionKind::Joint, &waypoints, duration);
        Ok(())
    }

    fn straight_move(&mut self, t: &Trans) -> Result<(), ControllerError> {
        let robot = self.options.robot;
        if Puma560::config_of(&self.joints) != self.config {
            return Err(ControllerError::StraightLineConfig);
        }
        let start = robot.fk(&self.joints);
        let end = robot.base * t.to_pose();
        let dist = (end.translation.vector - start.translation.vector).norm();
        let angle = start.rotation.angle_to(&end.rotation);
        let n = ((dist / STRAIGHT_STEP_M)
            .max(angle / STRAIGHT_STEP_RAD)
            .ceil() as usize)
            .clamp(1, STRAIGHT_MAX_SAMPLES);
        let mut waypoints = vec![self.joints];
        for k in 1..=n {
            let s = k as f64 / n as f64;
            let pose = start.lerp_slerp(&end, s);
            let prev = waypoints[waypoints.len() - 1];
            let sol = robot
                .ik_config(&pose, self.config, Some(&prev))
                .map_err(|_| ControllerError::LocationOutOfRange)?;
            // Follow the continuous branch: a straight line cannot jump a joint by a turn.
            let q = unwrap_toward(&sol.joints, &prev);
            if let Some(j) = robot.limits.first_violation(&q) {
                return Err(ControllerError::JointLimit(j as u8 + 1));
            }
            if (0..6).any(|i| (q[i] - prev[i]).abs() > STRAIGHT_MAX_JOINT_STEP) {
                return Err(ControllerError::StraightLineConfig);
            }
            waypoints.push(q);
        }
        let scale = self.speed as f64 / 100.0;
        let duration =
            (dist / self.options.linear_speed).max(angle / self.options.angular_speed) / scale;
        self.run_motion(MotionKind::Straight, &waypoints, duration);
        Ok(())
    }

    fn run_motion(&mut self, kind: MotionKind, waypoints: &[Joints], duration: f64) {
        let motion = ToolMotion {
            kind,
            start_s: self.clock_s,
            duration_s: duration,
            waypoints,
            robot: &self.options.robot,
        };
        self.cell.move_tool(&motion);
        self.joints = waypoints[waypoints.len() - 1];
        self.pass_time(duration);
    }

    fn pass_time(&mut self, dt: f64) {
        self.clock_s += dt;
        let wall = dt * self.options.time_scale;
        if wall > 0.0 && wall.is_finite() {
            std::thread::sleep(Duration::from_secs_f64(wall.min(3600.0)));
        }
    }

    /// Serves the dialect on `port` until `stop` is set. Lines end at CR (a LF right after a
    /// CR is ignored; a lone LF also ends a line, for terminal programs); backspace edits.
    /// A port error that means "nobody is on the other end" (EIO on a pty whose device end
    /// was closed) is waited out, so a host may disconnect and reconnect.
    pub fn serve<P: BytePort>(&mut self, port: &mut P, stop: &AtomicBool) -> io::Result<()> {
        port.set_read_timeout(Duration::from_millis(50))?;
        let mut line: Vec<u8> = Vec::new();
        let mut last_cr = false;
        let mut buf = [0u8; 256];
        while !stop.load(Ordering::Relaxed) {
            let n = match port.read(&mut buf) {
                Ok(0) => {
                    std::thread::sleep(Duration::from_millis(20));
                    continue;
                }
                Ok(n) => n,
                Err(e) if is_timeout(&e) => continue,
                Err(e) if e.raw_os_error() == Some(5) => {
                    // EIO: the device end is closed; wait for a host.
                    std::thread::sleep(Duration::from_millis(50));
                    continue;
                }
                Err(e) => return Err(e),
            };
            for &b in &buf[..n] {
                match b {
                    b'\n' if last_cr => {}
                    b'\r' | b'\n' => {
                        let text = String::from_utf8_lossy(&line).into_owned();
                        line.clear();
                        let out = self.handle_line(&text);
                        if !out.is_empty() {
                            port.write_all(&out)?;
                            port.flush()?;
                        }
                    }
                    0x08 | 0x7f => {
                        line.pop();
                    }
                    _ => line.push(b),
                }
                last_cr = b == b'\r';
            }
        }
        Ok(())
    }
}

impl<C: Cell + 'static> SimController<C> {
    /// Starts the controller on a new pty in its own thread. The returned handle holds the
    /// device end (for a host in this process: [`SimHandle::take_device`]) and its path (for a
    /// host elsewhere), and keeps the device open so the line stays up between hosts.
    pub fn spawn(mut self) -> io::Result<SimHandle<C>> {
        let (mut controller_end, device) = pty_pair().map_err(io::Error::from)?;
        let path = super::port::device_path(&device)
            .ok_or_else(|| io::Error::other("pty has no device path"))?;
        let keepalive = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)?;
        let stop = Arc::new(AtomicBool::new(false));
        let stop2 = stop.clone();
        let thread = std::thread::Builder::new()
            .name("sim-controller".into())
            .spawn(move || {
                let result = self.serve(&mut controller_end, &stop2);
                (self, result)
            })?;
        Ok(SimHandle {
            device_path: path,
            device: Some(device),
            _keepalive: keepalive,
            stop,
            thread,
        })
    }
}

/// A controller running on a pty in its own thread.
pub struct SimHandle<C: Cell> {
    device_path: String,
    device: Option<serialport::TTYPort>,
    _keepalive: std::fs::File,
    stop: Arc<AtomicBool>,
    thread: JoinHandle<(SimController<C>, io::Result<()>)>,
}

impl<C: Cell> SimHandle<C> {
    /// The pty device path a host opens (e.g. `/dev/pts/7`).
    pub fn device_path(&self) -> &str {
        &self.device_path
    }

    /// The device end as an open port, for a host in this process (once).
    pub fn take_device(&mut self) -> Option<serialport::TTYPort> {
        self.device.take()
    }

    /// Stops serving and gives the controller back (its cell, joints, clock), with the
    /// serve loop's result.
    pub fn stop(self) -> io::Result<SimController<C>> {
        self.stop.store(true, Ordering::Relaxed);
        match self.thread.join() {
            Ok((ctrl, result)) => result.map(|_| ctrl),
            Err(_) => Err(io::Error::other("controller thread panicked")),
        }
    }
}
