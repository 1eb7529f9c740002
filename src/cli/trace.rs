//! `knotwork trace IMAGE [--depth DEPTH.png] [--camera CAMERA.json] [--json] [--overlay OUT.png]`.

use super::{CliError, print_json};
use crate::camera::Camera;
use crate::vision::{self, Calibration, PointPair, VisionError};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct TraceArgs {
    /// Overhead camera image (PNG or JPEG).
    pub image: PathBuf,
    /// Depth image of the same size (grey PNG, smaller = nearer); decides over/under.
    #[arg(long)]
    pub depth: Option<PathBuf>,
    /// Camera JSON (docs/formats.md): a `Camera`, or `{"pairs": [{"pixel": [u, v], "table":
    /// [x, y]}, …]}` with ≥ 4 pairs. Default: an overhead camera spanning 0.9 m of table.
    #[arg(long)]
    pub camera: Option<PathBuf>,
    /// Print the trace as JSON (docs/formats.md).
    #[arg(long)]
    pub json: bool,
    /// Write the overlay (contours numbered by segment, crossings, ends) to this PNG.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
    /// Where the standing end leaves the image, `U,V` in pixels (the rope may touch the
    /// border elsewhere, or its free end run out of view): the border run nearest is traced.
    #[arg(long, value_parser = parse_pixel)]
    pub standing: Option<crate::geometry::P2>,
}

pub(crate) fn parse_pixel(s: &str) -> Result<crate::geometry::P2, String> {
    let mut it = s.split(',').map(|t| t.trim().parse::<f64>());
    match (it.next(), it.next(), it.next()) {
        (Some(Ok(u)), Some(Ok(v)), None) if u.is_finite() && v.is_finite() => {
            Ok(crate::geometry::P2::new(u, v))
        }
        _ => Err(format!("expected U,V in pixels, got {s:?}")),
    }
}

/// Reads a camera JSON: a full `Camera`, or point pairs for a DLT calibration.
pub fn load_calibration(path: &Path) -> Result<(Calibration, Option<String>), CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::io(format!("cannot read camera {}: {e}", path.display())))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| CliError::rejected(format!("{}: not JSON: {e}", path.display())))?;
    if let Some(pairs) = v.get("pairs") {
        let pairs: Vec<PointPair> = serde_json::from_value(pairs.clone())
            .map_err(|e| CliError::rejected(format!("{}: bad pairs: {e}", path.display())))?;
        let cal = Calibration::from_pairs(&pairs)
            .map_err(|e| CliError::rejected(format!("{}: {e}", path.display())))?;
        let note = format!(
            "calibration from {} point pairs, RMS residual {:.3} px",
            pairs.len(),
            cal.residual_px
        );
        return Ok((cal, Some(note)));
    }
    let cam: Camera = serde_json::from_value(v)
        .map_err(|e| CliError::rejected(format!("{}: not a camera: {e}", path.display())))?;
    Ok((Calibration::from_camera(&cam), None))
}

pub fn run(a: TraceArgs) -> Result<(), CliError> {
    let img = vision::load_image(&a.image).map_err(|e| CliError::io(e.to_string()))?;
    let depth = match &a.depth {
        Some(p) => Some(vision::load_depth(p).map_err(|e| CliError::io(e.to_string()))?),
        None => None,
    };
    let (calib, note) = match &a.camera {
        Some(p) => load_calibration(p)?,
        None => (
            Calibration::from_camera(&Camera::overhead(img.width(), img.height(), 0.9)),
            None,
        ),
    };
    let options = vision::TraceOptions {
        standing_hint: a.standing,
        ..Default::default()
    };
    let (traced, failure) = match vision::trace_with(&img, depth.as_ref(), &calib, &options) {
        Ok(t) => (t, None),
        Err(VisionError::TrackingLost {
            u,
            v,
            partial: Some(p),
        }) => (
            *p,
            Some(format!(
                "tracking lost at pixel ({u:.1}, {v:.1}); partial graph shown"
            )),
        ),
        Err(VisionError::Retraced {
            u,
            v,
            partial: Some(p),
        }) => (
            *p,
            Some(format!(
                "tracking came back onto traced rope at pixel ({u:.1}, {v:.1}) (a wrong turn at \
                 a crossing before there); partial graph shown"
            )),
        ),
        Err(e) => return Err(CliError::rejected(format!("{}: {e}", a.image.display()))),
    };
    if let Some(out) = &a.overlay {
        vision::overlay::draw(&img, &traced, &calib)
            .save(out)
            .map_err(|e| CliError::io(format!("cannot write {}: {e}", out.display())))?;
    }
    if a.json {
        let mut v = traced.to_json(&calib);
        if let Some(n) = &note {
            v["calibration"] = serde_json::json!(n);
        }
        if let Some(f) = &failure {
            v["error"] = serde_json::json!(f);
        }
        print_json(&v);
    } else {
        if let Some(n) = &note {
            println!("{n}");
        }
        println!("{}", traced.graph);
        println!(
            "width {:.1} px, {} midline points, {:.2} ms",
            traced.width_px,
            traced.pixel_path.len(),
            traced.ms
        );
        for w in &traced.warnings {
            println!("warning: {w}");
        }
    }
    match failure {
        Some(f) => Err(CliError::rejected(format!("{}: {f}", a.image.display()))),
        None => Ok(()),
    }
}
