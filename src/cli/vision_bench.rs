//! `knotwork vision-bench [--images 500] [--seed 1] [--json] [--intensity-only] [--save DIR]`.

use super::{CliError, print_json};
use crate::vision::bench;
use rand::SeedableRng;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct VisionBenchArgs {
    /// Number of rendered images.
    #[arg(long, default_value_t = 500)]
    pub images: usize,
    /// Seed of the dataset.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Decide over/under from intensity only (ignore the rendered depth).
    #[arg(long)]
    pub intensity_only: bool,
    /// Save each image that fails (RGB, truth Gauss code in the name) to this folder.
    #[arg(long)]
    pub save: Option<PathBuf>,
}

pub fn run(a: VisionBenchArgs) -> Result<(), CliError> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(a.seed);
    let mut outs = Vec::with_capacity(a.images);
    let mut crossings = 0;
    for i in 0..a.images {
        let t0 = std::time::Instant::now();
        let Some(s) = bench::make_sample(&mut rng, i, i % 9) else {
            continue;
        };
        let gen_ms = t0.elapsed().as_secs_f64() * 1e3;
        crossings += s.truth.crossings.len();
        let o = bench::score(&s, !a.intensity_only);
        if let Some(dir) = &a.save
            && !o.gauss_exact
        {
            std::fs::create_dir_all(dir).map_err(|e| CliError::io(e.to_string()))?;
            let p = dir.join(format!("img{i:04}_{}.png", s.preset));
            s.rgb.save(&p).map_err(|e| CliError::io(e.to_string()))?;
            eprintln!(
                "img{i:04} {} (made in {gen_ms:.0} ms, traced in {:.1} ms): truth {:?} error {:?}",
                s.preset,
                o.ms,
                s.truth.gauss_code(),
                o.error
            );
        }
        outs.push(o);
    }
    let r = bench::summarise(&outs, a.seed, crossings);
    if a.json {
        print_json(&serde_json::to_value(&r).map_err(|e| CliError::io(e.to_string()))?);
    } else {
        println!(
            "{} images (seed {}), {:.2} crossings each\ngauss exact {:.1}%  crossing count {:.1}%  \
             over/under {:.1}%\ncontour RMS {:.3} px  median {:.2} ms  p95 {:.2} ms  errors {}",
            r.images,
            r.seed,
            r.mean_crossings,
            100.0 * r.gauss_exact_rate,
            100.0 * r.crossing_count_accuracy,
            100.0 * r.over_under_accuracy,
            r.contour_rms_px,
            r.ms_median,
            r.ms_p95,
            r.errors
        );
    }
    Ok(())
}
