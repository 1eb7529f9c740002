//! IK solves per second: one configuration (`ik_config`) and all eight (`ik`), on poses of
//! random in-limit configurations.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use knotwork::robot::{Joints, Puma560};
use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn poses(n: usize) -> (Vec<Isometry3<f64>>, Vec<Joints>) {
    let robot = Puma560::bare();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let qs: Vec<Joints> = (0..n)
        .map(|_| {
            std::array::from_fn(|i| rng.random_range(robot.limits.lower[i]..=robot.limits.upper[i]))
        })
        .collect();
    (qs.iter().map(|q| robot.fk(q)).collect(), qs)
}

fn bench(c: &mut Criterion) {
    let robot = Puma560::bare();
    let (ps, qs) = poses(1024);
    let mut g = c.benchmark_group("ik");
    g.throughput(Throughput::Elements(ps.len() as u64));
    g.bench_function("one_config", |b| {
        b.iter(|| {
            for (p, q) in ps.iter().zip(&qs) {
                black_box(
                    robot
                        .ik_config(black_box(p), Puma560::config_of(q), None)
                        .ok(),
                );
            }
        })
    });
    g.bench_function("all_eight", |b| {
        b.iter(|| {
            for p in &ps {
                black_box(robot.ik(black_box(p)));
            }
        })
    });
    g.bench_function("fk", |b| {
        b.iter(|| {
            for q in &qs {
                black_box(robot.fk(black_box(q)));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
