//! Knot-graph construction speed: crossings of a 10 000-point centreline.

use criterion::{Criterion, criterion_group, criterion_main};
use knotwork::geometry::P3;
use knotwork::knot::KnotGraph;
use std::hint::black_box;

/// A trochoid with 20 loops (19–20 crossings), 10 000 points, heights varying so crossings are
/// decided.
fn trochoid(n: usize) -> Vec<P3> {
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64 * 20.0 * std::f64::consts::TAU;
            P3::new(
                0.01 * t - 0.03 * t.sin(),
                0.03 * t.cos(),
                0.01 + 0.005 * t.sin(),
            )
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let pts = trochoid(10_000);
    c.bench_function("knot_graph_10000_points", |b| {
        b.iter(|| {
            KnotGraph::from_centerline(black_box(&pts))
                .unwrap()
                .crossings
                .len()
        })
    });
    let small = trochoid(500);
    c.bench_function("knot_graph_500_points", |b| {
        b.iter(|| {
            KnotGraph::from_centerline(black_box(&small))
                .unwrap()
                .crossings
                .len()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
