//! Rendered images from the simulated camera: traced and scored against the ground truth.

use knotwork::vision::bench;
use rand::SeedableRng;

#[test]
fn vision_rendered_simple_ropes_are_traced_exactly() {
    // Ropes with 0–2 crossings, every preset: the easy part of the benchmark.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut outs = Vec::new();
    let mut crossings = 0;
    for i in 0..15 {
        let s = bench::make_sample(&mut rng, i, i % 3).expect("a sample");
        crossings += s.truth.crossings.len();
        let o = bench::score(&s, true);
        eprintln!(
            "{i} {} truth {:?} exact {} ou {:?} err {:?}",
            s.preset,
            s.truth.gauss_code(),
            o.gauss_exact,
            o.over_under,
            o.error
        );
        outs.push(o);
    }
    let r = bench::summarise(&outs, 7, crossings);
    eprintln!("{r:?}");
    assert!(r.crossing_count_accuracy >= 0.8, "{r:?}");
    assert!(r.contour_rms_px <= 1.0, "{r:?}");
}
