//! `knotwork vision-bench [--images 500] [--seed 1] [--json] [--intensity-only] [--save DIR]
//! [--from N] [--verbose]`.
//!
//! Streams: each image is rendered, traced (with the rendered depth, and again from intensity
//! alone), scored and dropped, so memory stays that of one image.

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
    /// Score the main figures with over/under from intensity only (ignore the rendered depth).
    /// Both are always reported; this picks which one the main keys describe.
    #[arg(long)]
    pub intensity_only: bool,
    /// Save each image that fails, or whose contour RMS error is over 1 px (RGB, and its depth
    /// as 16-bit mm), to this folder.
    #[arg(long)]
    pub save: Option<PathBuf>,
    /// Score only images from this index on (the earlier ones are still generated, so the
    /// dataset is the same).
    #[arg(long, default_value_t = 0)]
    pub from: usize,
    /// Print one line per failing image to stderr (and per image whose contour RMS error is
    /// over 1 px, the ones that weigh on the pooled RMS): the codes, and for a wrong trace
    /// the pixel where its midline first leaves the true one (a wrong turn), or that it
    /// follows it as far as it goes (a crossing or over/under wrong, or a trace cut short).
    #[arg(long)]
    pub verbose: bool,
}

pub fn run(a: VisionBenchArgs) -> Result<(), CliError> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(a.seed);
    let mut outs = Vec::with_capacity(a.images);
    let mut other = Vec::with_capacity(a.images);
    let mut crossings = 0;
    let mut render_ms = Vec::with_capacity(a.images);
    for i in 0..a.images {
        let t0 = std::time::Instant::now();
        let Some(recipe) = bench::make_recipe(&mut rng, i, i % 9) else {
            continue;
        };
        if i < a.from {
            continue;
        }
        let s = recipe.render();
        let gen_ms = t0.elapsed().as_secs_f64() * 1e3;
        render_ms.push(gen_ms);
        crossings += s.truth.crossings.len();
        let o = bench::score(&s, !a.intensity_only);
        let o2 = bench::score(&s, a.intensity_only);
        let failed = !o.gauss_exact || !o2.gauss_exact || o.error.is_some();
        let rms = (o.sq_err / o.points.max(1) as f64).sqrt();
        if (failed || rms > 1.0) && (a.verbose || a.save.is_some()) {
            eprintln!(
                "img{i:04} {} (made in {gen_ms:.0} ms, traced in {:.1} ms, contour RMS {rms:.2} px \
                 over {} points): truth {} | {} {} | {} {}{}{}",
                s.preset,
                o.ms,
                o.points,
                s.truth.gauss_code(),
                if a.intensity_only {
                    "intensity"
                } else {
                    "depth"
                },
                o.code,
                if a.intensity_only {
                    "depth"
                } else {
                    "intensity"
                },
                o2.code,
                o.error
                    .as_ref()
                    .map(|e| format!(" error: {e}"))
                    .unwrap_or_default(),
                match (o.gauss_exact, o.leaves_truth_at) {
                    (true, _) => String::new(),
                    (false, Some(p)) =>
                        format!(" | leaves the true midline at ({:.0}, {:.0})", p.x, p.y),
                    (false, None) => " | follows the true midline as far as it goes".to_string(),
                },
            );
        }
        if let Some(dir) = &a.save
            && (failed || rms > 1.0)
        {
            std::fs::create_dir_all(dir).map_err(|e| CliError::io(e.to_string()))?;
            let p = dir.join(format!("img{i:04}_{}.png", s.preset));
            s.rgb.save(&p).map_err(|e| CliError::io(e.to_string()))?;
            let d = dir.join(format!("img{i:04}_{}_depth.png", s.preset));
            s.depth_mm()
                .save(&d)
                .map_err(|e| CliError::io(e.to_string()))?;
        }
        outs.push(o);
        other.push(o2);
    }
    let mut r = bench::summarise(&outs, a.seed, crossings);
    let r2 = bench::summarise(&other, a.seed, crossings);
    let (d, n) = if a.intensity_only {
        (r2.clone(), r.clone())
    } else {
        (r.clone(), r2.clone())
    };
    r.over_under_accuracy_depth = d.over_under_accuracy;
    r.gauss_exact_rate_depth = d.gauss_exact_rate;
    r.over_under_accuracy_intensity = n.over_under_accuracy;
    r.over_under_accuracy_found_depth = d.over_under_accuracy_found;
    r.over_under_accuracy_found_intensity = n.over_under_accuracy_found;
    r.gauss_exact_rate_intensity = n.gauss_exact_rate;
    r.over_under_source = if a.intensity_only {
        "intensity"
    } else {
        "depth"
    };
    render_ms.sort_by(|a, b| a.total_cmp(b));
    r.render_ms_median = render_ms.get(render_ms.len() / 2).copied().unwrap_or(0.0);
    if a.json {
        print_json(&serde_json::to_value(&r).map_err(|e| CliError::io(e.to_string()))?);
    } else {
        println!(
            "{} images (seed {}), {:.2} crossings each\ngauss exact {:.1}%  crossing count {:.1}%  \
             over/under {:.1}% (depth {:.1}%, intensity only {:.1}%; of crossings found: depth \
             {:.1}%, intensity {:.1}%; gauss exact intensity only {:.1}%)\ncontour RMS {:.3} px  median {:.2} ms  p95 {:.2} ms  errors {}  \
             (sample made in {:.1} ms median)",
            r.images,
            r.seed,
            r.mean_crossings,
            100.0 * r.gauss_exact_rate,
            100.0 * r.crossing_count_accuracy,
            100.0 * r.over_under_accuracy,
            100.0 * r.over_under_accuracy_depth,
            100.0 * r.over_under_accuracy_intensity,
            100.0 * r.over_under_accuracy_found_depth,
            100.0 * r.over_under_accuracy_found_intensity,
            100.0 * r.gauss_exact_rate_intensity,
            r.contour_rms_px,
            r.ms_median,
            r.ms_p95,
            r.errors,
            r.render_ms_median,
        );
    }
    Ok(())
}
