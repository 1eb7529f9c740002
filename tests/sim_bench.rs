//! The benchmark scene of issue 4 as a test: random carries over the rope (grasp, lift 10 cm,
//! carry 30 cm over the rope, lower, drop) must never pass rope through rope, stretch it by 1 %
//! or leave capsules overlapping by 10 % of the diameter. `knotwork sim-bench` runs the same
//! scene for as long as one likes; this runs two minutes of simulated time of it (about 40
//! carries) on two seeds, which is what fits in the CI budget.

use knotwork::sim::{SimParams, bench};

fn assert_sound(seed: u64) {
    let report = bench::run(100, 120.0, seed, SimParams::default()).unwrap();
    assert!(
        report.carries >= 30,
        "seed {seed}: {} carries",
        report.carries
    );
    assert_eq!(
        report.pass_throughs, 0,
        "seed {seed}: {:?}",
        report.first_pass_throughs
    );
    assert!(
        report.max_stretch < 0.01,
        "seed {seed}: stretch {} at {:?}",
        report.max_stretch,
        report.max_stretch_at
    );
    assert!(
        report.max_penetration_m < 0.1 * report.diameter,
        "seed {seed}: penetration {} m at {:?}",
        report.max_penetration_m,
        report.max_penetration_at
    );
}

#[test]
fn random_carries_never_pass_rope_through_rope_seed_1() {
    assert_sound(1);
}

#[test]
fn random_carries_never_pass_rope_through_rope_seed_4() {
    assert_sound(4);
}
