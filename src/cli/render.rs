//! `knotwork render --seed N [--rope PRESET] -o image.png [--depth depth.png] [--truth truth.json]`:
//! a random starting state of the simulated cell, as the overhead camera sees it.

use super::CliError;
use crate::camera::Camera;
use crate::sim::{RenderOptions, Renderer, RopeSpec, StartOptions, World};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    /// Seed of the random starting state (the same seed gives the same image).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Rope preset: nylon-6mm, nylon-12mm, stiff-8mm, soft-5mm, bench.
    #[arg(long, default_value = "nylon-6mm")]
    pub rope: String,
    /// Output RGB image (PNG or JPEG by extension).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
    /// Also write the aligned depth image: 16-bit PNG, millimetres from the camera.
    #[arg(long)]
    pub depth: Option<PathBuf>,
    /// Also write the ground truth (centreline, knot graph in table and pixel coordinates,
    /// camera) as JSON (docs/formats.md).
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Image width and height in pixels.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    #[arg(long, default_value_t = 480)]
    pub height: u32,
    /// Metres of table across the image's width.
    #[arg(long, default_value_t = 0.9)]
    pub view_width: f64,
    /// Image style: clean (no noise, plain table), default, or harsh (noise and uneven light).
    #[arg(long, default_value = "default")]
    pub style: String,
    /// Sensor noise (8-bit levels, standard deviation); overrides the style's.
    #[arg(long)]
    pub noise: Option<f64>,
    /// Lighting gradient strength 0..0.6; overrides the style's.
    #[arg(long)]
    pub gradient: Option<f64>,
}

pub fn run(a: RenderArgs) -> Result<(), CliError> {
    let spec = RopeSpec::preset(&a.rope).map_err(|e| CliError::rejected(e.to_string()))?;
    if !(16..=8192).contains(&a.width) || !(16..=8192).contains(&a.height) {
        return Err(CliError::rejected(format!(
            "image size {}x{} must be 16..=8192 pixels a side",
            a.width, a.height
        )));
    }
    if !(a.view_width.is_finite() && (0.2..=3.0).contains(&a.view_width)) {
        return Err(CliError::rejected(format!(
            "--view-width {} must be 0.2..=3.0 m",
            a.view_width
        )));
    }
    let mut options = match a.style.as_str() {
        "clean" => RenderOptions::clean(),
        "default" => RenderOptions::default(),
        "harsh" => RenderOptions::harsh(),
        other => {
            return Err(CliError::rejected(format!(
                "unknown --style `{other}`; known styles: clean, default, harsh"
            )));
        }
    };
    if let Some(n) = a.noise {
        if !(n.is_finite() && (0.0..=100.0).contains(&n)) {
            return Err(CliError::rejected(format!("--noise {n} must be 0..=100")));
        }
        options.noise_sigma = n;
    }
    if let Some(g) = a.gradient {
        if !(g.is_finite() && (0.0..=0.9).contains(&g)) {
            return Err(CliError::rejected(format!(
                "--gradient {g} must be 0..=0.9"
            )));
        }
        options.lighting_gradient = g;
    }
    options.seed = a.seed;
    let camera = Camera::overhead(a.width, a.height, a.view_width);
    let start = StartOptions {
        camera: camera.clone(),
        ..StartOptions::default()
    };
    let world =
        World::random_start(spec, a.seed, &start).map_err(|e| CliError::rejected(e.to_string()))?;
    let renderer = Renderer::new(camera.clone(), options);
    let frame = renderer.render(&world);
    frame
        .save_rgb(&a.output)
        .map_err(|e| CliError::io(format!("{}: {e}", a.output.display())))?;
    if let Some(p) = &a.depth {
        frame
            .save_depth_png(p)
            .map_err(|e| CliError::io(format!("{}: {e}", p.display())))?;
    }
    if let Some(p) = &a.truth {
        let truth = crate::sim::render::truth_json(&world, &camera, a.seed)
            .map_err(|e| CliError::rejected(e.to_string()))?;
        let text = serde_json::to_string_pretty(&truth).map_err(|e| CliError::io(e.to_string()))?;
        std::fs::write(p, text + "\n")
            .map_err(|e| CliError::io(format!("{}: {e}", p.display())))?;
    }
    Ok(())
}
