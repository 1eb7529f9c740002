//! Sessions (design.md "Files a user keeps"): every run is recorded in `sessions/NAME/` as
//! `session.json` (the program, each command with the clicks it was made from, the controller
//! transcript, timestamps, rope and camera settings) and `frames/NNN.png` (each image a
//! `create` took). Files are written atomically (temp file + rename) so a crash never leaves a
//! half-written session, and a damaged `session.json` is reported, never silently replaced.

use super::model::Mode;
use crate::camera::Camera;
use crate::cell::Frame;
use crate::geometry::P2;
use crate::lang::parametric::Command;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// Format version of `session.json`.
pub const SESSION_VERSION: u32 = 1;

fn now_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_millis() as u64)
        .unwrap_or(0)
}

/// One command as the user made it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandRecord {
    /// The command as printed (and run).
    pub command: String,
    /// The image clicks it was synthesized from (pixels): grasp 1, move 3, none otherwise.
    pub clicks: Vec<[f64; 2]>,
    pub mode: Mode,
    /// Milliseconds since the Unix epoch.
    pub started_ms: u64,
    pub finished_ms: Option<u64>,
    /// `Some("ok")` or `Some("error: …")` once the cell has answered (Execute only).
    pub result: Option<String>,
    /// The frame number (frames/NNN.png) that was current when the command was made.
    #[serde(default)]
    pub frame: Option<usize>,
}

impl CommandRecord {
    pub fn new(command: &Command, clicks: &[P2], mode: Mode) -> CommandRecord {
        CommandRecord {
            command: command.to_string(),
            clicks: clicks.iter().map(|p| [p.x, p.y]).collect(),
            mode,
            started_ms: now_ms(),
            finished_ms: None,
            result: if mode == Mode::Preview {
                Some("preview".into())
            } else {
                None
            },
            frame: None,
        }
    }

    pub fn finish(&mut self, ok: bool, error: Option<String>) {
        self.finished_ms = Some(now_ms());
        self.result = Some(if ok {
            "ok".into()
        } else {
            format!("error: {}", error.unwrap_or_default())
        });
    }
}

/// The contents of `session.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SessionFile {
    pub version: u32,
    pub created_ms: u64,
    pub updated_ms: u64,
    /// The cell as it described itself (simulated seed and rope preset, or port and baud).
    pub cell: Option<String>,
    pub camera: Option<Camera>,
    pub program: String,
    pub commands: Vec<CommandRecord>,
    pub transcript: Vec<String>,
    /// Frame files, relative to the session folder, in order.
    pub frames: Vec<String>,
}

/// Why a session could not be written or read, in words.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error(
        "{path} is damaged ({reason}); it was left as it is — move it away or choose another session name"
    )]
    Damaged { path: String, reason: String },
    #[error("{0}")]
    Image(String),
}

fn io(path: &Path, source: std::io::Error) -> SessionError {
    SessionError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Writes `bytes` to `path` atomically (the core's temp file + rename), creating the folder
/// first, so readers see the old file or the new one, never a torn one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    crate::session::write_atomically(path, bytes)
}

/// Reads a session folder's `session.json`.
pub fn load_session(dir: &Path) -> Result<SessionFile, SessionError> {
    let path = dir.join("session.json");
    let text = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
    let s: SessionFile = serde_json::from_str(&text).map_err(|e| SessionError::Damaged {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    if s.version != SESSION_VERSION {
        return Err(SessionError::Damaged {
            path: path.display().to_string(),
            reason: format!("version {} (this build reads {SESSION_VERSION})", s.version),
        });
    }
    Ok(s)
}

/// Loads one recorded frame.
pub fn load_frame(dir: &Path, name: &str) -> Result<image::RgbImage, SessionError> {
    let path = dir.join(name);
    image::open(&path)
        .map(|i| i.to_rgb8())
        .map_err(|e| SessionError::Image(format!("{}: {e}", path.display())))
}

/// Records one session as it happens.
pub struct SessionRecorder {
    dir: PathBuf,
    created_ms: u64,
    frames: Vec<String>,
}

impl SessionRecorder {
    /// Opens `dir` for a new session, or continues the one there. A damaged `session.json`
    /// is an error (it is never overwritten).
    pub fn create(dir: &Path) -> Result<SessionRecorder, SessionError> {
        std::fs::create_dir_all(dir.join("frames")).map_err(|e| io(dir, e))?;
        if dir.join("session.json").exists() {
            let old = load_session(dir)?;
            return Ok(SessionRecorder {
                dir: dir.to_path_buf(),
                created_ms: old.created_ms,
                frames: old.frames,
            });
        }
        Ok(SessionRecorder {
            dir: dir.to_path_buf(),
            created_ms: now_ms(),
            frames: Vec::new(),
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// Writes frames/NNN.png.
    pub fn add_frame(&mut self, frame: &Frame) -> Result<(), SessionError> {
        let name = format!("frames/{:03}.png", self.frames.len());
        let path = self.dir.join(&name);
        let mut png = Vec::new();
        frame
            .image
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .map_err(|e| SessionError::Image(e.to_string()))?;
        write_atomic(&path, &png).map_err(|e| io(&path, e))?;
        self.frames.push(name);
        Ok(())
    }

    /// Rewrites session.json.
    pub fn save(
        &mut self,
        program: &str,
        commands: &[CommandRecord],
        transcript: &[String],
        camera: Option<Camera>,
        cell: Option<String>,
    ) -> Result<(), SessionError> {
        let file = SessionFile {
            version: SESSION_VERSION,
            created_ms: self.created_ms,
            updated_ms: now_ms(),
            cell,
            camera,
            program: program.to_string(),
            commands: commands.to_vec(),
            transcript: transcript.to_vec(),
            frames: self.frames.clone(),
        };
        let path = self.dir.join("session.json");
        let text =
            serde_json::to_string_pretty(&file).map_err(|e| SessionError::Image(e.to_string()))?;
        write_atomic(&path, text.as_bytes()).map_err(|e| io(&path, e))
    }
}
