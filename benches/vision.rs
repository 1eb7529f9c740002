//! Criterion benchmarks of `vision::trace`: each real photo (when ../shared/data/real-rope is
//! present) and, when the simulated renderer is available, rendered 640×480 images.

use criterion::{Criterion, criterion_group, criterion_main};
use knotwork::camera::Camera;
use knotwork::vision::{self, Calibration};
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

criterion_group!(benches, real_photos);
criterion_main!(benches);
