//! The rendered benchmark of `knotwork vision-bench`: random ropes lying on the table with
//! 0–8 crossings, every rope preset, noise and lighting varied, rendered by the simulated
//! camera, traced, and compared with the ground truth.
//!
//! The ropes are drawn as smooth random curves (a heading driven by a slowly varying
//! curvature, steered away from the image edges) that enter from outside the image, so the
//! standing end trails out of view as in the paper; the over strand at each crossing is lifted
//! by one diameter with a smooth bump, as a rope resting on another. Curves are rejected when
//! the truth would be ambiguous to any camera: crossings flatter than 25°, crossings closer than
//! four diameters, or strands touching without crossing.

use super::{Calibration, trace};
use crate::camera::Camera;
use crate::geometry::{P2, P3, segment_intersection};
use crate::knot::KnotGraph;
use crate::sim::{PRESET_NAMES, RenderOptions, Renderer, RopeSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// One rendered test image with its truth.
pub struct Sample {
    pub rgb: image::RgbImage,
    pub depth: super::DepthMap,
    pub truth: KnotGraph,
    /// The true centreline projected to pixels.
    pub truth_pixels: Vec<P2>,
    pub camera: Camera,
    pub preset: String,
}

/// The benchmark's numbers (JSON keys of `knotwork vision-bench --json`).
#[derive(Clone, Debug, Serialize)]
pub struct VisionBenchReport {
    pub images: usize,
    pub seed: u64,
    pub gauss_exact_rate: f64,
    pub crossing_count_accuracy: f64,
    pub over_under_accuracy: f64,
    /// Over/under right among the true crossings that were found (a traced crossing within
    /// three widths): the decision itself, apart from tracking failures.
    pub over_under_accuracy_found: f64,
    pub contour_rms_px: f64,
    pub ms_median: f64,
    pub ms_p95: f64,
    /// Images whose trace returned an error.
    pub errors: usize,
    /// Mean number of crossings per image.
    pub mean_crossings: f64,
    /// Which over/under source the keys above describe: `"depth"` or `"intensity"`.
    pub over_under_source: &'static str,
    /// Over/under accuracy and Gauss-code exact rate with over/under from the rendered depth.
    pub over_under_accuracy_depth: f64,
    pub gauss_exact_rate_depth: f64,
    /// The same from the intensity image alone (no depth given to `trace`).
    pub over_under_accuracy_intensity: f64,
    pub over_under_accuracy_found_depth: f64,
    pub over_under_accuracy_found_intensity: f64,
    pub gauss_exact_rate_intensity: f64,
    /// Median time to make one sample (random rope, checks, render), ms.
    pub render_ms_median: f64,
}

/// A random smooth rope path in the table plane entering from outside the camera's view.
fn random_path(rng: &mut ChaCha8Rng, cam: &Camera, diameter: f64, loops: f64) -> Vec<P2> {
    let hx = cam.width as f64 / 2.0 * cam.metres_per_pixel();
    let hy = cam.height as f64 / 2.0 * cam.metres_per_pixel();
    let side = rng.random_range(0..4);
    let t: f64 = rng.random_range(-0.6..0.6);
    let (mut p, mut heading) = match side {
        0 => (P2::new(-hx - 0.03, t * hy), 0.0),
        1 => (P2::new(hx + 0.03, t * hy), std::f64::consts::PI),
        2 => (P2::new(t * hx, -hy - 0.03), std::f64::consts::FRAC_PI_2),
        _ => (P2::new(t * hx, hy + 0.03), -std::f64::consts::FRAC_PI_2),
    };
    heading += rng.random_range(-0.4..0.4);
    let ds = 0.002;
    let length = rng.random_range(0.7..1.1) * (1.0 + 0.15 * loops);
    let n = (length / ds) as usize;
    let kmax = 1.0 / (3.0 * diameter).max(0.025);
    let mut kappa = 0.0f64;
    let mut target = 0.0f64;
    let mut pts = Vec::with_capacity(n);
    let margin = 0.04;
    for i in 0..n {
        pts.push(p);
        if i % 40 == 0 {
            let amp = 6.0 + 5.0 * loops;
            target = rng.random_range(-amp..amp);
        }
        kappa += (target - kappa) * 0.05;
        let mut k = kappa;
        // Steer back toward the centre when near (or outside) the edge of the view.
        let inside = i as f64 * ds > 0.06;
        if inside && (p.x.abs() > hx - margin || p.y.abs() > hy - margin) {
            let to_c = (-p.coords).normalize();
            let dir = crate::geometry::unit(heading);
            let turn = crate::geometry::cross2(&dir, &to_c);
            k = 25.0 * turn.signum().max(if turn == 0.0 { 1.0 } else { -1.0 });
        }
        heading += k.clamp(-kmax.max(25.0), kmax.max(25.0)) * ds;
        p += crate::geometry::unit(heading) * ds;
    }
    pts
}

/// A crossing of a generated path: the two piece indices and where.
type PathCrossing = (usize, usize, P2);

/// Checks the path is unambiguous and returns its crossings as (i, j, point, sin angle).
fn check_path(pts: &[P2], diameter: f64, hx: f64, hy: f64) -> Option<Vec<PathCrossing>> {
    let n = pts.len();
    let ds = 0.002;
    let end = pts[n - 1];
    if end.x.abs() > hx - 0.03 || end.y.abs() > hy - 0.03 {
        return None;
    }
    // Once inside the view the rope must stay inside it.
    let first_in = pts
        .iter()
        .position(|p| p.x.abs() < hx - 0.01 && p.y.abs() < hy - 0.01)?;
    if pts[first_in..]
        .iter()
        .any(|p| p.x.abs() > hx - 0.01 || p.y.abs() > hy - 0.01)
    {
        return None;
    }
    // A uniform grid of cells a few diameters wide: each point is compared only with the
    // points of its own and neighbouring cells.
    let cell = (4.0 * diameter).max(0.01);
    let key = |p: &P2| {
        (
            ((p.x + hx + 0.1) / cell) as i64,
            ((p.y + hy + 0.1) / cell) as i64,
        )
    };
    let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
    for (i, p) in pts.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    let neighbours = |p: &P2| {
        let (cx, cy) = key(p);
        let mut v = Vec::new();
        for dy in -1..=1 {
            for dx in -1..=1 {
                if let Some(c) = grid.get(&(cx + dx, cy + dy)) {
                    v.extend_from_slice(c);
                }
            }
        }
        v
    };
    let mut crossings = Vec::new();
    for i in 0..n - 1 {
        for j in neighbours(&pts[i]) {
            if j < i + 2 || j + 1 >= n {
                continue;
            }
            if let Some((s, _)) = segment_intersection(&pts[i], &pts[i + 1], &pts[j], &pts[j + 1]) {
                let a = (pts[i + 1] - pts[i]).normalize();
                let b = (pts[j + 1] - pts[j]).normalize();
                if crate::geometry::cross2(&a, &b).abs() < 25f64.to_radians().sin() {
                    return None;
                }
                crossings.push((i, j, pts[i] + (pts[i + 1] - pts[i]) * s));
            }
        }
        if crossings.len() > 10 {
            return None;
        }
    }
    for (k, c) in crossings.iter().enumerate() {
        for d in &crossings[k + 1..] {
            if (c.2 - d.2).norm() < 4.0 * diameter {
                return None;
            }
        }
    }
    // No touching without crossing, and the free end clear of other strands.
    let near = |p: P2| crossings.iter().any(|c| (c.2 - p).norm() < 3.5 * diameter);
    let gap = (3.0 * diameter / ds) as usize + 2;
    for i in (0..n).step_by(2) {
        if near(pts[i]) {
            continue;
        }
        for j in neighbours(&pts[i]) {
            if j < i + gap || near(pts[j]) {
                continue;
            }
            let lim = if j + 3 >= n {
                3.0 * diameter
            } else {
                1.8 * diameter
            };
            if (pts[i] - pts[j]).norm() < lim {
                return None;
            }
        }
    }
    Some(crossings)
}

/// One sample before it is rendered: its rope, truth and render options. Drawing a recipe
/// takes all of the benchmark's random numbers and rendering takes none, so a test or
/// `vision-bench --from N` reaches image N of the dataset by drawing the recipes before it
/// without rendering them (rendering is most of a sample's cost).
pub struct Recipe {
    centre: Vec<P3>,
    diameter: f64,
    colour: [u8; 3],
    truth: KnotGraph,
    options: RenderOptions,
    preset: &'static str,
}

/// Makes one sample aiming at `target` crossings (0–8); `None` after too many rejections.
pub fn make_sample(rng: &mut ChaCha8Rng, index: usize, target: usize) -> Option<Sample> {
    Some(make_recipe(rng, index, target)?.render())
}

/// Draws one sample's recipe aiming at `target` crossings (0–8); `None` after too many
/// rejections.
pub fn make_recipe(rng: &mut ChaCha8Rng, index: usize, target: usize) -> Option<Recipe> {
    let cam = Camera::default();
    let preset = PRESET_NAMES[index % PRESET_NAMES.len()];
    let spec = RopeSpec::preset(preset).ok()?;
    let d = spec.diameter;
    let (hx, hy) = (
        cam.width as f64 / 2.0 * cam.metres_per_pixel(),
        cam.height as f64 / 2.0 * cam.metres_per_pixel(),
    );
    let mut best: Option<(Vec<P2>, Vec<PathCrossing>)> = None;
    for _attempt in 0..60 {
        let path = random_path(rng, &cam, d, target as f64);
        let Some(cr) = check_path(&path, d, hx, hy) else {
            continue;
        };
        let better = best
            .as_ref()
            .is_none_or(|b| cr.len().abs_diff(target) < b.1.len().abs_diff(target));
        if better {
            let hit = cr.len() == target;
            best = Some((path, cr));
            if hit {
                break;
            }
        }
    }
    let (path, crossings) = best?;
    // Heights: resting on the table, lifted by a diameter over each crossing's over strand.
    let r = d / 2.0;
    let mut z = vec![r; path.len()];
    let ds = 0.002;
    let half = (2.5 * d / ds).ceil() as i64;
    for &(i, j, _) in &crossings {
        let over = if rng.random_bool(0.5) { i } else { j };
        for k in -half..=half {
            let idx = over as i64 + k;
            if idx < 0 || idx >= path.len() as i64 {
                continue;
            }
            let x = k as f64 / half as f64 * std::f64::consts::FRAC_PI_2;
            let bump = d * x.cos().powi(2);
            let zi = &mut z[idx as usize];
            *zi = zi.max(r + bump);
        }
    }
    let centre: Vec<P3> = path
        .iter()
        .zip(&z)
        .map(|(p, &z)| P3::new(p.x, p.y, z))
        .collect();
    let truth = KnotGraph::from_centerline(&centre).ok()?;
    let options = RenderOptions {
        noise_sigma: rng.random_range(0.0..8.0),
        lighting_gradient: rng.random_range(0.0..0.45),
        gradient_angle: rng.random_range(0.0..std::f64::consts::TAU),
        table_texture: rng.random_bool(0.7),
        shadows: true,
        blur: rng.random_bool(0.5),
        draw_gripper: false,
        seed: rng.random(),
        ..RenderOptions::default()
    };
    Some(Recipe {
        centre,
        diameter: d,
        colour: spec.colour,
        truth,
        options,
        preset,
    })
}

impl Recipe {
    /// Renders the recipe with the simulated camera.
    pub fn render(self) -> Sample {
        self.render_with(Camera::default())
    }

    /// [`Recipe::render`] through another camera (a finer one shows the rope wider).
    pub fn render_with(self, cam: Camera) -> Sample {
        let renderer = Renderer::new(cam.clone(), self.options);
        let frame = renderer.render_rope(&self.centre, self.diameter, self.colour);
        let truth_pixels = self.centre.iter().filter_map(|p| cam.project(p)).collect();
        // Whole millimetres, as a depth camera gives them and as `--save` and `knotwork render`
        // write them: a saved failure traces as it was scored.
        let depth = super::DepthMap {
            width: frame.width() as usize,
            height: frame.height() as usize,
            data: frame
                .depth
                .iter()
                .map(|d| (d * 1000.0).round() / 1000.0)
                .collect(),
        };
        Sample {
            rgb: frame.rgb,
            depth,
            truth: self.truth,
            truth_pixels,
            camera: cam,
            preset: self.preset.to_string(),
        }
    }
}

impl Sample {
    /// The depth as 16-bit millimetres, as `knotwork render` saves it.
    pub fn depth_mm(&self) -> image::ImageBuffer<image::Luma<u16>, Vec<u16>> {
        let data = self
            .depth
            .data
            .iter()
            .map(|d| (d * 1000.0).round().clamp(0.0, 65535.0) as u16)
            .collect();
        image::ImageBuffer::from_raw(self.depth.width as u32, self.depth.height as u32, data)
            .unwrap_or_else(|| image::ImageBuffer::new(1, 1))
    }
}

/// Per-image outcome.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The traced signed Gauss code (empty when nothing was traced).
    pub code: String,
    pub gauss_exact: bool,
    pub count_ok: bool,
    pub over_under: (usize, usize),
    /// True crossings with a traced crossing within 3 widths (the over/under decisions made).
    pub matched: usize,
    pub sq_err: f64,
    pub points: usize,
    pub ms: f64,
    pub error: Option<String>,
    /// Where the traced midline first leaves the true one (image px), on an image traced
    /// wrong: `None` where it follows the truth throughout (then an over/under or a crossing
    /// is wrong, not the path).
    pub leaves_truth_at: Option<P2>,
}

/// Traces one sample and scores it. `use_depth` decides over/under from depth.
pub fn score(sample: &Sample, use_depth: bool) -> Outcome {
    let cal = Calibration::from_camera(&sample.camera);
    let res = trace(&sample.rgb, use_depth.then_some(&sample.depth), &cal);
    let (traced, error) = match res {
        Ok(t) => (Some(t), None),
        Err(super::VisionError::TrackingLost { partial, u, v }) => (
            partial.map(|b| *b),
            Some(format!("lost at ({u:.0}, {v:.0})")),
        ),
        Err(super::VisionError::Retraced { partial, u, v }) => (
            partial.map(|b| *b),
            Some(format!("retraced at ({u:.0}, {v:.0})")),
        ),
        Err(e) => (None, Some(e.to_string())),
    };
    let Some(t) = traced else {
        return Outcome {
            code: String::new(),
            gauss_exact: false,
            count_ok: false,
            over_under: (0, sample.truth.crossings.len()),
            matched: 0,
            sq_err: 0.0,
            points: 0,
            ms: 0.0,
            error,
            leaves_truth_at: None,
        };
    };
    let gauss_exact = error.is_none() && t.graph.gauss_code() == sample.truth.gauss_code();
    let count_ok = t.graph.crossings.len() == sample.truth.crossings.len();
    // Over/under: each true crossing matched to the nearest traced one within 3 rope widths.
    let (mut ok, mut matched) = (0, 0);
    for c in &sample.truth.crossings {
        let pc = cal.to_pixel(c.at);
        let near = t
            .graph
            .crossings
            .iter()
            .map(|k| ((cal.to_pixel(k.at) - pc).norm(), k))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((dist, k)) = near
            && dist < 3.0 * t.width_px.max(3.0)
        {
            matched += 1;
            if (k.over_arc_length < k.under_arc_length) == (c.over_arc_length < c.under_arc_length)
            {
                ok += 1;
            }
        }
    }
    let mut sq = 0.0;
    for p in &t.pixel_path {
        let d = crate::geometry::distance_to_polyline(*p, &sample.truth_pixels);
        sq += d * d;
    }
    let leaves_truth_at = (!gauss_exact)
        .then(|| leaves_truth_at(&sample.truth_pixels, &t.pixel_path, t.width_px))
        .flatten();
    Outcome {
        code: t.graph.gauss_code(),
        gauss_exact,
        count_ok,
        over_under: (ok, sample.truth.crossings.len()),
        matched,
        sq_err: sq,
        points: t.pixel_path.len(),
        ms: t.ms,
        error,
        leaves_truth_at,
    }
}

/// Where `traced` first leaves `truth` (both midlines in image px, from the standing end),
/// walking along both: each traced point is matched to the truth within a little behind and
/// a few widths ahead of the last match, and the first farther than 1.2 widths from that
/// stretch is where the track went its own way (a wrong turn at a blob, an end carried on).
/// `None` where the traced midline follows the truth to its end.
pub fn leaves_truth_at(truth: &[P2], traced: &[P2], width: f64) -> Option<P2> {
    if truth.len() < 2 || traced.is_empty() {
        return None;
    }
    let cum = super::arc_lengths(truth);
    // The truth piece nearest `p` among pieces `lo..hi`, and the distance.
    let nearest = |p: P2, lo: usize, hi: usize| {
        (lo..hi)
            .map(|k| {
                let d = crate::geometry::distance_to_polyline(p, &truth[k..k + 2]);
                (d, k)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
    };
    let pieces = truth.len() - 1;
    let (_, mut at) = nearest(traced[0], 0, pieces)?;
    for &p in traced {
        let (back, ahead) = (cum[at] - 2.0 * width, cum[at] + 8.0 * width);
        let lo = cum.partition_point(|&c| c < back).min(pieces - 1);
        let hi = cum.partition_point(|&c| c <= ahead).clamp(lo + 1, pieces);
        let (d, k) = nearest(p, lo, hi)?;
        if d > 1.2 * width {
            return Some(p);
        }
        at = k;
    }
    None
}

/// Runs the benchmark over `images` samples from `seed`.
pub fn run(images: usize, seed: u64, use_depth: bool) -> VisionBenchReport {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut outs = Vec::with_capacity(images);
    let mut crossings = 0usize;
    for i in 0..images {
        let Some(s) = make_sample(&mut rng, i, i % 9) else {
            continue;
        };
        crossings += s.truth.crossings.len();
        outs.push(score(&s, use_depth));
    }
    summarise(&outs, seed, crossings)
}

/// The report of a set of outcomes.
pub fn summarise(outs: &[Outcome], seed: u64, crossings: usize) -> VisionBenchReport {
    let n = outs.len().max(1) as f64;
    let frac = |f: &dyn Fn(&Outcome) -> bool| outs.iter().filter(|o| f(o)).count() as f64 / n;
    let (ou_ok, ou_n) = outs
        .iter()
        .fold((0, 0), |a, o| (a.0 + o.over_under.0, a.1 + o.over_under.1));
    let (sq, pts) = outs
        .iter()
        .fold((0.0, 0), |a, o| (a.0 + o.sq_err, a.1 + o.points));
    let mut ms: Vec<f64> = outs.iter().filter(|o| o.points > 0).map(|o| o.ms).collect();
    ms.sort_by(|a, b| a.total_cmp(b));
    let pct = |q: f64| {
        if ms.is_empty() {
            0.0
        } else {
            ms[((ms.len() - 1) as f64 * q).round() as usize]
        }
    };
    VisionBenchReport {
        images: outs.len(),
        seed,
        gauss_exact_rate: frac(&|o| o.gauss_exact),
        crossing_count_accuracy: frac(&|o| o.count_ok),
        over_under_accuracy: if ou_n == 0 {
            1.0
        } else {
            ou_ok as f64 / ou_n as f64
        },
        over_under_accuracy_found: {
            let m: usize = outs.iter().map(|o| o.matched).sum();
            if m == 0 { 1.0 } else { ou_ok as f64 / m as f64 }
        },
        contour_rms_px: if pts == 0 {
            0.0
        } else {
            (sq / pts as f64).sqrt()
        },
        ms_median: pct(0.5),
        ms_p95: pct(0.95),
        errors: outs.iter().filter(|o| o.error.is_some()).count(),
        mean_crossings: crossings as f64 / n,
        over_under_source: "",
        over_under_accuracy_depth: f64::NAN,
        gauss_exact_rate_depth: f64::NAN,
        over_under_accuracy_intensity: f64::NAN,
        over_under_accuracy_found_depth: f64::NAN,
        over_under_accuracy_found_intensity: f64::NAN,
        gauss_exact_rate_intensity: f64::NAN,
        render_ms_median: f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(from: (f64, f64), to: (f64, f64), n: usize) -> Vec<P2> {
        (0..=n)
            .map(|k| {
                let t = k as f64 / n as f64;
                P2::new(from.0 + (to.0 - from.0) * t, from.1 + (to.1 - from.1) * t)
            })
            .collect()
    }

    #[test]
    fn a_track_that_follows_the_truth_never_leaves_it() {
        // The truth in 4 px pieces, the track every pixel and 2 px off to one side.
        let truth = line((0.0, 100.0), (400.0, 100.0), 100);
        let traced = line((0.0, 102.0), (390.0, 102.0), 390);
        assert_eq!(leaves_truth_at(&truth, &traced, 6.0), None);
    }

    #[test]
    fn a_track_that_turns_off_is_caught_where_it_turns() {
        // The truth runs on to the right; the track turns down at x = 200 onto rope of its
        // own (a strand crossing there, say), and is caught within a width and a half.
        let truth = line((0.0, 100.0), (400.0, 100.0), 100);
        let mut traced = line((0.0, 100.0), (200.0, 100.0), 200);
        traced.extend(line((200.0, 100.0), (200.0, 300.0), 200));
        let p = leaves_truth_at(&truth, &traced, 6.0).expect("left");
        assert!((p - P2::new(200.0, 108.0)).norm() < 2.0, "{p:?}");
    }

    #[test]
    fn a_track_that_jumps_to_a_later_stretch_lying_near_leaves_the_truth() {
        // The rope comes back along itself 20 px below (a long loop); a track that hops
        // across to the return stretch, skipping the loop, has left the truth, though every
        // point of it lies on the rope.
        let mut truth = line((0.0, 100.0), (300.0, 100.0), 75);
        truth.extend(line((300.0, 100.0), (300.0, 120.0), 5).into_iter().skip(1));
        truth.extend(line((300.0, 120.0), (0.0, 120.0), 75).into_iter().skip(1));
        let mut traced = line((0.0, 100.0), (100.0, 100.0), 100);
        traced.extend(line((100.0, 100.0), (100.0, 120.0), 20).into_iter().skip(1));
        traced.extend(line((100.0, 120.0), (0.0, 120.0), 100).into_iter().skip(1));
        let p = leaves_truth_at(&truth, &traced, 6.0).expect("left");
        assert!(
            (p.x - 100.0).abs() < 1.0 && p.y > 100.0 && p.y < 120.0,
            "{p:?}"
        );
    }
}
