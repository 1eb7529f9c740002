//! Criterion benchmarks of `vision::trace`: each real photo (when ../shared/data/real-rope is
//! present) and rendered 640×480 images (with depth, and intensity only), and of the simulated
//! camera's renderer (one 640×480 RGB + depth frame).

use criterion::{Criterion, criterion_group, criterion_main};
use knotwork::camera::Camera;
use knotwork::sim::{RenderOptions, Renderer, RopeSpec, StartOptions, World};
use knotwork::vision::{self, Calibration, bench};
use rand::SeedableRng;
use std::hint::black_box;
use std::path::PathBuf;

fn real_photos(c: &mut Criterion) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/real-rope");
    if !dir.join("img0.jpg").exists() {
        eprintln!(
            "notice: {} absent; real-photo benchmarks skipped",
            dir.display()
        );
        return;
    }
    let mut g = c.benchmark_group("trace_real");
    for n in [0, 7, 12, 17, 25, 38, 52, 65] {
        let Ok(img) = vision::load_image(&dir.join(format!("img{n}.jpg"))) else {
            continue;
        };
        let cal = Calibration::from_camera(&Camera::overhead(img.width(), img.height(), 0.9));
        g.bench_function(format!("img{n}"), |b| {
            b.iter(|| black_box(vision::trace(black_box(&img), None, &cal).ok()))
        });
    }
    g.finish();
}

/// Rendered benchmark images (the vision-bench dataset, seed 1) with 0, 2, 4, 6, 8 crossings
/// aimed at.
fn rendered(c: &mut Criterion) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let samples: Vec<bench::Sample> = (0..9)
        .filter_map(|i| bench::make_sample(&mut rng, i, i % 9))
        .step_by(2)
        .collect();
    let mut g = c.benchmark_group("trace_rendered_640x480");
    for (k, s) in samples.iter().enumerate() {
        let cal = Calibration::from_camera(&s.camera);
        let n = s.truth.crossings.len();
        g.bench_function(format!("s{k}_{n}x_depth"), |b| {
            b.iter(|| black_box(vision::trace(black_box(&s.rgb), Some(&s.depth), &cal).ok()))
        });
        g.bench_function(format!("s{k}_{n}x_intensity"), |b| {
            b.iter(|| black_box(vision::trace(black_box(&s.rgb), None, &cal).ok()))
        });
    }
    g.finish();
}

fn render(c: &mut Criterion) {
    let world = World::random_start(
        RopeSpec::preset("nylon-6mm").unwrap(),
        2,
        &StartOptions::default(),
    )
    .unwrap();
    let mut g = c.benchmark_group("render");
    let r = Renderer::new(Camera::default(), RenderOptions::default());
    g.bench_function("frame_640x480_rgb_depth", |b| {
        b.iter(|| black_box(r.render(black_box(&world))))
    });
    let harsh = Renderer::new(Camera::default(), RenderOptions::harsh());
    g.bench_function("frame_640x480_harsh", |b| {
        b.iter(|| black_box(harsh.render(black_box(&world))))
    });
    g.bench_function("new_renderer_640x480", |b| {
        b.iter(|| black_box(Renderer::new(Camera::default(), RenderOptions::default())))
    });
    g.finish();
}

criterion_group!(benches, real_photos, rendered, render);
criterion_main!(benches);
