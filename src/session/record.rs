//! Sessions (design.md "Files a user keeps"): every run records `sessions/NAME/session.json`
//! (the program, each command with the clicks it came from, the controller transcript,
//! timestamps, rope and camera settings) and `frames/NNN.png` (every image a `create` took).
//! The JSON is rewritten atomically after every command, so a crash loses at most the command
//! under way; a damaged file is reported with its line and column, never replaced.

use super::write_atomically;
use crate::camera::Camera;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Where the commands went.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CellSettings {
    Simulated {
        seed: u64,
        rope: String,
    },
    Serial {
        port: String,
        baud: u32,
    },
    DryRun,
    /// A cell as it described itself (the workbench connects through factories and keeps the
    /// cell's own words), or none yet.
    Described {
        description: String,
    },
}

/// One command as it ran.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandRecord {
    /// 1-based, in the order run.
    pub index: usize,
    /// Canonical parametric text.
    pub text: String,
    /// The image points (pixels) the user clicked to make it, if it was made by pointing.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub clicks: Vec<[f64; 2]>,
    /// Seconds since the Unix epoch.
    pub started: f64,
    pub finished: f64,
    /// `ok`, `error: …` in words, `preview` (made in Preview, nothing sent) or `running`
    /// (the cell had not answered when the file was written).
    pub outcome: String,
    /// Made in the workbench's Preview mode: nothing went on the line.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub preview: bool,
    /// The frame a `create` took, relative to the session folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// The Gauss code vision saw, for `create`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gauss_code: Option<String>,
    /// Lines sent and received for this command.
    #[serde(default)]
    pub transcript: Vec<String>,
}

/// The whole session file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SessionData {
    pub format: String,
    pub version: u32,
    pub name: String,
    pub created: f64,
    pub cell: CellSettings,
    pub camera: Option<Camera>,
    /// The program being run or built, as text.
    pub program: String,
    pub commands: Vec<CommandRecord>,
    /// Every frame taken, in order, relative to the session folder (`frames/NNN.png`).
    #[serde(default)]
    pub frames: Vec<String>,
    /// The whole controller transcript, where it was not kept per command.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub transcript: Vec<String>,
}

/// Why a session could not be opened or written.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error(
        "{path}:{line}:{column}: error: the session file is damaged ({message}); it was left as it is — restore it from a copy or start a new session"
    )]
    Damaged {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: not a knotwork session (format `{format}`, version {version})")]
    Foreign {
        path: String,
        format: String,
        version: u32,
    },
    #[error("{path}: a session of that name exists already; choose another name")]
    Exists { path: String },
}

/// Seconds since the Unix epoch.
pub fn now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// A session folder being written.
#[derive(Debug)]
pub struct Session {
    pub dir: PathBuf,
    pub data: SessionData,
}

const FORMAT: &str = "knotwork-session";

impl Session {
    /// Starts `root/NAME/` (NAME defaults to `run-<unix seconds>`); refuses an existing one.
    pub fn create(
        root: &Path,
        name: Option<&str>,
        cell: CellSettings,
        camera: Option<Camera>,
        program: &str,
    ) -> Result<Session, SessionError> {
        let created = now();
        let name = name
            .map(str::to_string)
            .unwrap_or_else(|| format!("run-{}", created as u64));
        let dir = root.join(&name);
        let io = |source| SessionError::Io {
            path: dir.display().to_string(),
            source,
        };
        if dir.join("session.json").exists() {
            return Err(SessionError::Exists {
                path: dir.display().to_string(),
            });
        }
        std::fs::create_dir_all(dir.join("frames")).map_err(io)?;
        let s = Session {
            dir: dir.clone(),
            data: SessionData {
                format: FORMAT.into(),
                version: 1,
                name,
                created,
                cell,
                camera,
                program: program.into(),
                commands: Vec::new(),
                frames: Vec::new(),
                transcript: Vec::new(),
            },
        };
        s.save()?;
        Ok(s)
    }

    /// Reopens a session folder for replay.
    pub fn open(dir: &Path) -> Result<Session, SessionError> {
        let path = dir.join("session.json");
        let p = path.display().to_string();
        let text = std::fs::read_to_string(&path).map_err(|source| SessionError::Io {
            path: p.clone(),
            source,
        })?;
        let data: SessionData = serde_json::from_str(&text).map_err(|e| {
            let (line, column, message) = crate::lang::diagnostic::json_error_parts(&e);
            SessionError::Damaged {
                path: p.clone(),
                line,
                column,
                message,
            }
        })?;
        if data.format != FORMAT || data.version != 1 {
            return Err(SessionError::Foreign {
                path: p,
                format: data.format,
                version: data.version,
            });
        }
        Ok(Session {
            dir: dir.to_path_buf(),
            data,
        })
    }

    /// Writes session.json atomically.
    pub fn save(&self) -> Result<(), SessionError> {
        let path = self.dir.join("session.json");
        let text = serde_json::to_string_pretty(&self.data).unwrap_or_default();
        write_atomically(&path, text.as_bytes()).map_err(|source| SessionError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Continues the session in `root/NAME/` if there is one (a damaged one is an error and is
    /// left alone), else starts it: the workbench records into one folder across restarts.
    pub fn open_or_create(
        root: &Path,
        name: &str,
        cell: CellSettings,
        camera: Option<Camera>,
        program: &str,
    ) -> Result<Session, SessionError> {
        let dir = root.join(name);
        if dir.join("session.json").exists() {
            Session::open(&dir)
        } else {
            Session::create(root, Some(name), cell, camera, program)
        }
    }

    /// Saves the next frame as `frames/NNN.png` (NNN counts frames from 000), lists it in
    /// `frames` and returns its path relative to the session folder.
    pub fn add_frame(&mut self, image: &image::RgbImage) -> Result<String, SessionError> {
        let rel = format!("frames/{:03}.png", self.data.frames.len());
        let path = self.dir.join(&rel);
        let mut bytes = Vec::new();
        image
            .write_to(
                &mut std::io::Cursor::new(&mut bytes),
                image::ImageFormat::Png,
            )
            .map_err(|e| SessionError::Io {
                path: path.display().to_string(),
                source: std::io::Error::other(e),
            })?;
        std::fs::create_dir_all(self.dir.join("frames")).map_err(|source| SessionError::Io {
            path: path.display().to_string(),
            source,
        })?;
        write_atomically(&path, &bytes).map_err(|source| SessionError::Io {
            path: path.display().to_string(),
            source,
        })?;
        self.data.frames.push(rel.clone());
        self.save()?;
        Ok(rel)
    }

    /// Appends a command record and saves.
    pub fn record(&mut self, rec: CommandRecord) -> Result<(), SessionError> {
        self.data.commands.push(rec);
        self.save()
    }

    /// Loads a recorded frame for replay.
    pub fn load_frame(&self, rel: &str) -> Result<image::RgbImage, SessionError> {
        let path = self.dir.join(rel);
        image::open(&path)
            .map(|i| i.to_rgb8())
            .map_err(|e| SessionError::Io {
                path: path.display().to_string(),
                source: std::io::Error::other(e),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_session_round_trips_and_keeps_its_frames() {
        let root = tempfile::tempdir().unwrap();
        let cell = CellSettings::Simulated {
            seed: 7,
            rope: "nylon-6mm".into(),
        };
        let mut s = Session::create(
            root.path(),
            Some("demo"),
            cell.clone(),
            Some(Camera::default()),
            "create\n",
        )
        .unwrap();
        let img = image::RgbImage::from_pixel(8, 6, image::Rgb([10, 20, 30]));
        let frame = s.add_frame(&img).unwrap();
        assert_eq!(frame, "frames/000.png");
        assert_eq!(s.data.frames, vec!["frames/000.png"]);
        s.record(CommandRecord {
            index: 1,
            text: "create".into(),
            clicks: vec![],
            started: 1.0,
            finished: 2.0,
            outcome: "ok".into(),
            preview: false,
            frame: Some(frame.clone()),
            gauss_code: Some(String::new()),
            transcript: vec!["> WHERE".into()],
        })
        .unwrap();
        let back = Session::open(&root.path().join("demo")).unwrap();
        assert_eq!(back.data, s.data);
        assert_eq!(back.load_frame(&frame).unwrap(), img);
        assert!(matches!(
            Session::create(root.path(), Some("demo"), cell.clone(), None, ""),
            Err(SessionError::Exists { .. })
        ));
        let again = Session::open_or_create(root.path(), "demo", cell, None, "").unwrap();
        assert_eq!(
            again.data, s.data,
            "an existing session is continued, not replaced"
        );
    }

    #[test]
    fn a_damaged_session_is_reported_and_left_alone() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("bad");
        std::fs::create_dir_all(&dir).unwrap();
        let damaged = "{\"format\": \"knotwork-session\",\n \"version\": 1,\n oops}";
        std::fs::write(dir.join("session.json"), damaged).unwrap();
        let e = Session::open(&dir).unwrap_err().to_string();
        assert!(e.contains("session.json:3:"), "{e}");
        assert!(e.contains("damaged"), "{e}");
        assert_eq!(
            std::fs::read_to_string(dir.join("session.json")).unwrap(),
            damaged
        );
    }
}
