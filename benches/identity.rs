//! Knot identity timings: Jones and Alexander polynomials of table knots and of 20-crossing
//! diagrams, and `identify` on a rope from graph to name.

use criterion::{Criterion, criterion_group, criterion_main};
use knotwork::knot::KnotGraph;
use knotwork::knot::identity::{Closure, Diagram, alexander, identify, jones};
use std::hint::black_box;

#[path = "../tests/ropes/mod.rs"]
mod ropes;

fn bench(c: &mut Criterion) {
    let k819 = Diagram::from_braid(3, &[1, 1, 1, 2, 1, 1, 1, 2]).unwrap();
    let twenty = Diagram::from_braid(
        5,
        &[[1, 1, 1, 2, 1, 1, 1, 2].as_slice(), &[3; 5], &[4; 7]].concat(),
    )
    .unwrap();
    let torus = Diagram::from_braid(
        3,
        &[1, 2]
            .repeat(9)
            .into_iter()
            .chain([1, -2])
            .collect::<Vec<_>>(),
    )
    .unwrap();
    c.bench_function("jones 8_19 (8 crossings)", |b| {
        b.iter(|| jones(black_box(&k819)))
    });
    c.bench_function("jones 8_19#5_1#7_1 (20 crossings)", |b| {
        b.iter(|| jones(black_box(&twenty)))
    });
    c.bench_function("jones twisted T(3,10) (20 crossings)", |b| {
        b.iter(|| jones(black_box(&torus)))
    });
    c.bench_function("alexander 20 crossings", |b| {
        b.iter(|| alexander(black_box(&twenty)))
    });
    let g = KnotGraph::from_centerline(&ropes::stevedore(100)).unwrap();
    c.bench_function("identify stevedore rope (graph to name)", |b| {
        b.iter(|| identify(black_box(&g), Closure::Over))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
