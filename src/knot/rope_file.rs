//! Rope files: JSON, either a bare array `[[x,y,z], ...]` or
//! `{"centerline": [[x,y,z], ...], "diameter": 0.01}` (table frame, metres).

use crate::geometry::P3;
use serde::Deserialize;
use std::path::Path;

/// A rope as read from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct RopeFile {
    pub centerline: Vec<P3>,
    /// Rope diameter in metres, when the file gives it.
    pub diameter: Option<f64>,
}

/// Why a rope file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum RopeFileError {
    #[error("{path}: cannot read the rope file: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error(
        "{path}:{line}:{column}: error: {message}\n  a rope file is [[x,y,z], ...] or \
         {{\"centerline\": [[x,y,z], ...], \"diameter\": 0.01}}"
    )]
    Syntax {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: point {index}: {message}")]
    Point {
        path: String,
        index: usize,
        message: String,
    },
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Shape {
    Bare(Vec<Vec<f64>>),
    Object {
        centerline: Vec<Vec<f64>>,
        #[serde(default)]
        diameter: Option<f64>,
    },
}

/// Reads a rope file from disk.
pub fn load_rope_file(path: &Path) -> Result<RopeFile, RopeFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| RopeFileError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_rope_json(&text, &path.display().to_string())
}

/// Parses rope JSON; `path` names the source in errors.
pub fn parse_rope_json(text: &str, path: &str) -> Result<RopeFile, RopeFileError> {
    let shape: Shape = serde_json::from_str(text).map_err(|e| {
        let (line, column, message) = crate::lang::diagnostic::json_error_parts(&e);
        RopeFileError::Syntax {
            path: path.to_string(),
            line,
            column,
            message,
        }
    })?;
    let (raw, diameter) = match shape {
        Shape::Bare(v) => (v, None),
        Shape::Object {
            centerline,
            diameter,
        } => (centerline, diameter),
    };
    if let Some(d) = diameter
        && !(d.is_finite() && d > 0.0)
    {
        return Err(RopeFileError::Point {
            path: path.to_string(),
            index: 0,
            message: format!("diameter {d} must be a positive number of metres"),
        });
    }
    let mut centerline = Vec::with_capacity(raw.len());
    for (index, p) in raw.iter().enumerate() {
        if p.len() != 3 {
            return Err(RopeFileError::Point {
                path: path.to_string(),
                index,
                message: format!("has {} coordinates; write it as [x, y, z]", p.len()),
            });
        }
        centerline.push(P3::new(p[0], p[1], p[2]));
    }
    Ok(RopeFile {
        centerline,
        diameter,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_shapes_parse() {
        let a = parse_rope_json("[[0,0,0],[1,0,0]]", "a.json").unwrap();
        assert_eq!(a.centerline.len(), 2);
        assert_eq!(a.diameter, None);
        let b =
            parse_rope_json(r#"{"centerline":[[0,0,0],[1,0,0.5]],"diameter":0.01}"#, "b").unwrap();
        assert_eq!(b.centerline[1], P3::new(1.0, 0.0, 0.5));
        assert_eq!(b.diameter, Some(0.01));
    }

    #[test]
    fn errors_say_where() {
        let e = parse_rope_json("[[0,0,0],\n[1,0]]", "r.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("r.json: point 1"), "{e}");
        let e = parse_rope_json("[[0,0,0],\n[1,0,", "r.json")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("r.json:2:"), "{e}");
    }
}
