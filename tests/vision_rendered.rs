//! Rendered images from the simulated camera: traced and scored against the ground truth.

use knotwork::vision::{self, Calibration, bench};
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
    // Measured: 14 of 15 exact, contour RMS 0.41 px.
    assert!(r.gauss_exact_rate >= 0.85, "{r:?}");
    assert!(r.crossing_count_accuracy >= 0.85, "{r:?}");
    assert!(r.contour_rms_px <= 0.5, "{r:?}");
}

#[test]
fn vision_rendered_depth_and_intensity_agree_on_a_single_crossing() {
    // Over/under from the depth image and from shading alone, on the same one-crossing ropes.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let (mut by_depth, mut by_shade, mut n) = (0, 0, 0);
    for i in 0..10 {
        let s = bench::make_sample(&mut rng, i, 1).expect("a sample");
        if s.truth.crossings.len() != 1 {
            continue;
        }
        n += 1;
        by_depth += bench::score(&s, true).over_under.0;
        by_shade += bench::score(&s, false).over_under.0;
    }
    eprintln!("{n} ropes: depth right {by_depth}, intensity right {by_shade}");
    assert!(n >= 5);
    assert!(by_depth as f64 >= 0.8 * n as f64, "depth {by_depth}/{n}");
    assert!(
        by_shade as f64 >= 0.6 * n as f64,
        "intensity {by_shade}/{n}"
    );
}

#[test]
fn vision_rendered_over_under_from_intensity_matches_depth() {
    // Ropes with 1–4 crossings, every preset, noise and lighting varied: over/under decided
    // from the image alone against the truth, at the crossings the trace found.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let (mut ok_i, mut ok_d, mut found_i, mut found_d) = (0, 0, 0, 0);
    for i in 0..30 {
        let Some(s) = bench::make_sample(&mut rng, i, 1 + i % 4) else {
            continue;
        };
        let d = bench::score(&s, true);
        let n = bench::score(&s, false);
        ok_d += d.over_under.0;
        found_d += d.matched;
        ok_i += n.over_under.0;
        found_i += n.matched;
    }
    eprintln!("depth {ok_d}/{found_d}, intensity {ok_i}/{found_i}");
    assert!(found_i >= 40, "{found_i} crossings found");
    assert!(
        ok_d as f64 >= 0.97 * found_d as f64,
        "depth {ok_d}/{found_d}"
    );
    assert!(
        ok_i as f64 >= 0.9 * found_i as f64,
        "intensity {ok_i}/{found_i}"
    );
}

#[test]
fn vision_rendered_shallow_crossings_are_crossed_not_bounced() {
    // Benchmark images (seed 1) with shallow crossings that the tracker once read as two
    // strands touching (taking the other strand's near arm at every pass, so the path covered
    // the rope but crossed itself nowhere): each must now give the true Gauss code.
    let hard = [5, 11, 21, 34, 49];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for i in 0..=*hard.last().unwrap() {
        let r = bench::make_recipe(&mut rng, i, i % 9);
        if !hard.contains(&i) {
            continue;
        }
        let s = r.expect("a sample").render();
        let o = bench::score(&s, true);
        assert!(
            o.gauss_exact,
            "image {i} ({}): truth {} traced {} error {:?}",
            s.preset,
            s.truth.gauss_code(),
            o.code,
            o.error
        );
    }
}

#[test]
fn vision_rendered_free_end_lying_on_a_strand_ends_there() {
    // Benchmark images (seed 1) whose free end lies across another strand just past a
    // crossing: the way ahead out of that blob is the other strand's, and following it ran
    // along traced rope again (refused as retraced). Going back now also tries ending the
    // rope inside the blob, which leaves nothing untraced.
    bench_exact(1, &[137, 191], "free end across a strand");
}

/// Traces the given benchmark images of dataset `seed` (with depth) and asserts each gives
/// the true Gauss code without an error. The earlier images' recipes are drawn too (not
/// rendered), so the dataset is the benchmark's.
fn bench_exact(seed: u64, hard: &[usize], why: &str) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for i in 0..=*hard.iter().max().unwrap() {
        let r = bench::make_recipe(&mut rng, i, i % 9);
        if !hard.contains(&i) {
            continue;
        }
        let s = r.expect("a sample").render();
        let o = bench::score(&s, true);
        assert!(
            o.gauss_exact && o.error.is_none(),
            "{why}: image {i} ({}): truth {} traced {} error {:?}",
            s.preset,
            s.truth.gauss_code(),
            o.code,
            o.error
        );
    }
}

/// Benchmark image `idx` of dataset `seed`, rendered.
fn bench_sample(seed: u64, idx: usize) -> bench::Sample {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for i in 0..idx {
        bench::make_recipe(&mut rng, i, i % 9);
    }
    bench::make_recipe(&mut rng, idx, idx % 9)
        .expect("a sample")
        .render()
}

/// Traces benchmark image `idx` of dataset `seed` (with depth) and asserts it gives the true
/// Gauss code with a contour RMS error under `max_rms_px`.
fn bench_exact_within(seed: u64, idx: usize, max_rms_px: f64) {
    let s = bench_sample(seed, idx);
    let o = bench::score(&s, true);
    let rms = (o.sq_err / o.points as f64).sqrt();
    assert!(
        o.gauss_exact,
        "image {idx}: code {} vs {}",
        o.code,
        s.truth.gauss_code()
    );
    assert!(
        rms < max_rms_px,
        "image {idx}: contour RMS {rms:.2} px over {} points",
        o.points
    );
}

#[test]
fn vision_rendered_strands_twisted_about_each_other_are_judged_on_their_own_side() {
    // Benchmark images (seed 2) where two strands cross twice a few widths apart at a shallow
    // angle, the other one on top the second time: the depth window of one crossing reached
    // the other's. A strand is now sampled only where it is nearer its own crossing.
    bench_exact(2, &[61, 158], "twisted strands");
}

#[test]
fn vision_rendered_blob_is_looked_past_again_from_farther_out() {
    // Benchmark images (seed 1) where the first look past a crossing took a hop of about a
    // width that was still inside it (merged strands, holes in the thresholded rope), and
    // its only way out skipped a loop or ran into a strand: with no other choice there,
    // going back could only end the rope inside the blob. Once the choices are used up the
    // blob is now looked past again from two and a half widths out, where the arms are apart.
    bench_exact(1, &[87, 314, 471, 474], "blob looked past again");
}

#[test]
fn vision_rendered_touch_is_mended_at_the_blob_that_paired_the_strands() {
    // Benchmark images where a whole track touched itself (two strands twisted about each
    // other traced as one crossing and then lying side by side, seed 1 image 205; a crossing
    // passed as two V turns, seed 2 images 8 and 35), and the blobs nearest the touch were
    // hops along the merged strands with no way out left: going back there ended the rope
    // inside them (rope left untraced) and dropped the choice at the blob that had paired
    // the strands wrongly. Such blobs are now passed over for a whole track's touches unless
    // ending the rope there leaves none untraced (a free end lying on a strand).
    bench_exact(1, &[205], "touch mended at the pairing blob");
    bench_exact(2, &[8, 35], "touch mended at the pairing blob");
}

#[test]
fn vision_rendered_crossing_at_the_image_entry_is_passed() {
    // Benchmark images (seed 1) where the rope crosses another strand within a width or two
    // of where it enters the image: the section a width in lay in the crossing, twice the
    // rope's width, and tracking started with that width and direction (no crossing found).
    bench_exact(1, &[192, 320, 472], "crossing at the entry");
}

#[test]
fn vision_rendered_free_end_lying_on_a_strand_crosses_it() {
    // Benchmark images (seed 1) whose free end lies on another strand with its tip hidden in
    // that strand's silhouette: the end was put on the strand's midline (no crossing), or the
    // track stopped there as lost.
    bench_exact(1, &[86, 145, 425], "free end on a strand");
}

#[test]
fn vision_rendered_ways_out_of_a_blob_are_reached_through_rope() {
    // Benchmark images where looking past a blob on wide arcs met another strand across the
    // table: seed 2 image 7, a free end lying on a strand, was joined to the loop three
    // widths beyond the gap (an extra crossing there); seed 1 image 483 took such a jump at
    // a crossing and skipped one. A way out is now taken only when the midline to it runs
    // through rope.
    bench_exact(1, &[483], "way out across the table");
    bench_exact(2, &[7], "way out across the table");
}

#[test]
fn vision_rendered_free_end_against_a_strand_is_kept_off_it_by_depth() {
    // Benchmark image (seed 1) whose free end runs into a crossing of two other strands and
    // stops there: the tracker put the end across both (two extra crossings). The depth shows
    // two rope layers there, not three, so the end is pulled back off them.
    bench_exact(1, &[89], "free end against strands");
}

#[test]
fn vision_rendered_wide_ropes_are_traced_binned_as_well_as_at_full_resolution() {
    // The benchmark's easy ropes (seed 7, 0–2 crossings) seen by cameras with two and three
    // times the resolution, so the ropes are 7–25 px wide: those estimated 10 px or wider are
    // traced on 2×2 or 3×3-binned pixels, and must come out as right as at 640×480, the
    // contour error in table terms no worse (RMS in pixels scales with the camera).
    use knotwork::camera::Camera;
    use knotwork::vision::{self, Calibration};
    for (scale, count) in [(2u32, 6), (3, 3)] {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (mut outs, mut crossings, mut binned) = (Vec::new(), 0, 0);
        for i in 0..count {
            let cam = Camera::overhead(640 * scale, 480 * scale, 0.9);
            let r = bench::make_recipe(&mut rng, i, i % 3).expect("a sample");
            let s = r.render_with(cam.clone());
            crossings += s.truth.crossings.len();
            let t = vision::trace(&s.rgb, Some(&s.depth), &Calibration::from_camera(&cam));
            let bin = t.as_ref().map_or(0, |t| t.bin);
            binned += usize::from(bin > 1);
            let o = bench::score(&s, true);
            eprintln!(
                "×{scale} {i} {} bin {bin} truth {:?} traced {} err {:?}",
                s.preset,
                s.truth.gauss_code(),
                o.code,
                o.error
            );
            outs.push(o);
        }
        let r = bench::summarise(&outs, 7, crossings);
        eprintln!("×{scale}: {r:?}");
        assert!(
            binned * 2 >= count,
            "×{scale}: only {binned} of {count} binned"
        );
        assert!(r.gauss_exact_rate >= 0.8, "×{scale}: {r:?}");
        assert!(r.contour_rms_px <= 0.5 * scale as f64, "×{scale}: {r:?}");
    }
}

#[test]
fn vision_rendered_depth_that_tells_nothing_leaves_it_to_the_intensity() {
    // Seed 1 image 444: a shallow crossing next to the border whose one strand's midline
    // runs off its crest, and both strands lie on the table where they part: the depth says
    // nothing there, and the intensity decides.
    bench_exact(1, &[444], "no significant depth difference");
}

#[test]
fn vision_rendered_strands_side_by_side_in_one_blob_are_not_taken_for_retraced_rope() {
    // Seed 1 image 373 and seed 2 image 59: two strands run side by side, the same way, for
    // several widths between two crossings, and the silhouette there is one wide blob. Each
    // pass's midline is drawn through it along the band's middle, so the second ran where the
    // first had, and the right way out was refused as rope traced again. Midlines drawn
    // through blobs no longer count as retraced rope.
    bench_exact(1, &[373], "side by side, seed 1");
    bench_exact(2, &[59], "side by side, seed 2");
}

#[test]
fn vision_rendered_free_end_crossing_is_judged_behind_the_end() {
    // Seed 2 image 115: the free end climbs onto a strand at a shallow angle and its tip lies
    // along it; the silhouette cannot show where the tip stops, and the strand's depth ahead
    // of the traced end read the tip lying on it, as if the strand were lifted. The strand is
    // now sampled only on the side the end comes from.
    bench_exact(2, &[115], "free end over a strand");
}

#[test]
fn vision_rendered_rope_leaving_the_border_at_a_slant_is_set_off_along_itself() {
    // Seed 4 images 6, 51 and 163 (a seed no change was tuned on): the rope leaves the image at
    // a shallow angle, or crosses a strand right at the entry, and the narrowest section at
    // the border was one the border cuts short, tilted along the border, so tracking set off
    // the wrong way (image 163: a 2-point track ending on the border). When the narrowest
    // uncut section points elsewhere, the track from it is tried too and the better kept.
    bench_exact(4, &[6, 51, 163], "slanted border start");
}

#[test]
fn vision_rendered_start_that_traces_no_rope_is_not_taken_for_a_whole_track() {
    // Seed 4 images 104 and 161: the start set off along the border ended at once, its path a
    // point or a few on the border with no rope pixel under them. A track that passed no blob
    // was taken as whole without counting the rope it left untraced, and the flood that counts
    // it had no seed: the other start was never tried. Short tracks are now counted, from the
    // rope beside them, or as leaving all the rope untraced.
    bench_exact(4, &[104, 161], "start that traces nothing");
}

#[test]
fn vision_rendered_rope_running_along_the_border_starts_where_it_leaves_the_image() {
    // Seed 3 image 179: the rope leaves the left edge nearly along it, and a sliver of its edge
    // shows along the border for 150 px below where it goes out. The track set off from that
    // sliver, its midline on the border a rope width and more from the rope's own: the image's
    // contour RMS error was 3.99 px (a third of the seed's pooled error). The path now starts
    // where its midline first lies half a width inside, continued straight back to the edge.
    bench_exact_within(3, 179, 0.6);
}

#[test]
fn vision_rendered_thin_rope_at_the_border_is_found_in_noise_and_between_coarse_samples() {
    // Seed 5 images 123 and 158 (a seed no change was tuned on), both a 3 px rope: refused
    // as not reaching the border. In 158 the rope leaves the top edge straight down columns
    // 189–191, between the coarse samples at 188 and 192, so no tile about it was computed;
    // a second coarse grid shifted by half a step now marks where rope may be as well. In 123
    // (a noisy image) one pixel of the rope's three on the bottom row is below the threshold,
    // leaving two runs of one; a pixel between two rope pixels on the border now counts.
    bench_exact(5, &[123, 158], "thin rope at the border");
}

#[test]
fn vision_rendered_start_direction_along_the_border_does_not_join_a_far_border_point() {
    // Seed 5 image 16: the rope meets the left edge on a bend, and its direction at the
    // first section ran nearly along the edge; the ray back along it met the bottom edge
    // 350 px away, and the midline began with a straight line across the table (contour RMS
    // 7.85 px). A ray meeting the border more than 3 widths away now gives way to the
    // nearest border point.
    bench_exact_within(5, 16, 1.0);
}

#[test]
fn vision_rendered_thin_rope_leaving_the_border_at_a_slant_is_started_on_itself() {
    // Seed 7 image 143 (a seed no change was tuned on): a 4 px rope leaves the top edge at
    // about 15 degrees. A step and a half in from its border run's centre is off the rope
    // (the rope has moved sideways by then), so no start section was found and the image was
    // refused as not reaching the border. The start is now the nearest rope point that far in
    // along the run.
    bench_exact(7, &[143], "thin rope leaving at a slant");
}

#[test]
fn vision_rendered_track_that_ends_at_once_is_tried_again_from_the_border_section() {
    // Seed 9 image 193: a 3 px rope in noise leaves the right edge at a slant, the direction
    // measured a width in came out 70 degrees off, and the track ended at once, a single
    // point (refused as a graph of "1 distinct point"). A track under two widths long is now
    // tried again from the border's own section, and the better kept.
    bench_exact(9, &[193], "track that ends at once");
}

#[test]
fn vision_rendered_waist_of_a_shallow_x_is_passed_not_taken_as_the_way_out() {
    // Where two thin strands cross at 30-50 degrees, their union along the bisector is
    // little wider than one strand, and the tracker took a section there as the way out of
    // the blob: turned onto the bisector, it left by the arm ahead that bent least from it,
    // often the other strand's (a V). Seed 10 image 13 (3.7 px rope, a 40 degree X): the
    // passes were paired wrongly and the second crossing's over/under came out reversed.
    // Seed 2 image 23, seed 3 image 186 and seed 5 image 60 were wrong the same way.
    bench_exact(10, &[13], "waist of a shallow X");
    bench_exact(2, &[23], "waist of a shallow X");
    bench_exact(3, &[186], "waist of a shallow X");
    bench_exact(5, &[60], "waist of a shallow X");
}

#[test]
fn vision_rendered_rope_with_no_whole_section_at_the_border_is_started_further_in() {
    // Seed 11 image 97 (a seed no change was tuned on): a 6 px rope leaves the right edge at
    // a steep slant. Every section across it on its border run met the border, the
    // narrowest ran along the border, and every start there ended after a few points: the
    // trace was a 5-point "rope" with no crossings, and no error. When every start at the
    // border ends at once, the rope is now started again two to four widths in.
    bench_exact(11, &[97], "no whole section at the border");
}

#[test]
fn vision_rendered_incoming_arm_is_the_one_just_traced_when_the_blob_is_entered_at_its_centre() {
    // Seed 11 image 30: a 4 px rope crosses itself at about 60 degrees. The blob was entered
    // 2 px from the centre of the circle its four arms were found on, and the direction back
    // to the entry pointed between two arms; the arm taken for the incoming one was the
    // other strand's, its opposite was a V, and the crossing vanished (2 crossings traced as
    // 1). The incoming arm there is now the one the path's last six widths run along.
    bench_exact(11, &[30], "blob entered at its centre");
}

#[test]
fn vision_rendered_blob_entered_at_its_centre_where_the_arm_readings_disagree_bends_least() {
    // Seed 11 images 52, 79 and 134, seed 9 image 61, seed 10 image 79 (none tuned on
    // before): each blob was entered within a width of the centre of its arms' circle, and
    // the direction back to the entry pointed squarely at an arm that was not the rope just
    // traced. Taken as the incoming arm, its opposite was a V, and a crossing vanished or
    // came out reversed. The incoming arm there is now the one the path's last six widths
    // run along, and where the two readings disagree the least-bending pairing decides.
    bench_exact(
        11,
        &[52, 79, 134],
        "arm readings disagree at a blob's centre",
    );
    bench_exact(9, &[61], "arm readings disagree at a blob's centre");
    bench_exact(10, &[79], "arm readings disagree at a blob's centre");
    // Two strands lying side by side in a long band (seed 4 image 6, seed 7 image 86): with
    // the true incoming arm, "the opposite arm first" swaps them (a band's arms come round the
    // circle in the same order as an X's); the least bending keeps each on its own side.
    bench_exact(4, &[6], "band of strands side by side");
    bench_exact(7, &[86], "band of strands side by side");
}

#[test]
fn vision_rendered_depth_lifts_are_the_true_crossings() {
    // The patches of rope standing more than a diameter and a half above the table pair off
    // one to one with the true crossings (each within a width and a half), on 40 benchmark
    // images of a seed not tuned on (0 to 8 crossings, every preset).
    use knotwork::vision::{Calibration, Channel, lifts, threshold::Coarse};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
    let (mut crossings, mut images) = (0, 0);
    for i in 0..40 {
        let Some(r) = bench::make_recipe(&mut rng, i, i % 9) else {
            continue;
        };
        let s = r.render();
        let cal = Calibration::from_camera(&s.camera);
        let ch = Channel::new(&s.rgb);
        let w = Coarse::new(&s.rgb).width_estimate().expect("a rope width");
        let found = lifts::lift_patches(
            &s.depth,
            |x, y| ch.inside_px(x as i64, y as i64),
            0.5 * w * w,
        )
        .expect("the rendered depth shows the table and the rope");
        let truth: Vec<_> = s
            .truth
            .crossings
            .iter()
            .map(|c| cal.to_pixel(c.at))
            .collect();
        assert_eq!(
            found.len(),
            truth.len(),
            "image {i} ({}): {} patches for {} crossings",
            s.preset,
            found.len(),
            truth.len()
        );
        for t in &truth {
            let near = found
                .iter()
                .filter(|l| (l.centre - t).norm() < 1.5 * w)
                .count();
            assert_eq!(
                near, 1,
                "image {i}: {near} patches within 1.5 widths of the crossing at {t:?}"
            );
        }
        crossings += truth.len();
        images += 1;
    }
    assert!(
        images >= 35 && crossings >= 80,
        "{images} images, {crossings} crossings"
    );
}

#[test]
fn vision_rendered_track_whose_crossings_the_depth_does_not_show_is_not_the_answer() {
    // Seed 1 image 439, seed 5 image 41, seed 6 image 41, seed 8 image 49, seed 11 image 7:
    // the first whole track had no touch, but a crossing where the depth shows none (two
    // strands touching, passed as a crossing) or none where it shows one (a crossing passed
    // as a V). Such a track is now kept only until the other choices near there are tried.
    for (seed, image) in [(1, 439), (5, 41), (6, 41), (8, 49), (11, 7)] {
        bench_exact(seed, &[image], "crossings the depth does not show");
    }
    // Seed 8 image 35 and seed 5 image 161: the whole track the depth agrees with was found
    // after 25 and over 48 goes back, more than the tracker used to allow.
    for (seed, image) in [(8, 35), (5, 161)] {
        bench_exact(
            seed,
            &[image],
            "crossings the depth does not show, found late",
        );
    }
}

#[test]
fn vision_rendered_track_still_doubted_is_searched_again() {
    // Every whole track the usual search found had a crossing the depth did not show, or none
    // where it showed one. Searched again with the least-bending pairing first at every
    // crossing: seed 4 image 141 and seed 9 image 183 (a very shallow X on thin rope).
    bench_exact(4, &[141], "bending first");
    bench_exact(9, &[183], "bending first");
    // With the first way out of each blob near the doubts taken last.
    for (seed, image) in [(1, 385), (4, 61), (5, 44), (7, 158), (11, 62)] {
        bench_exact(seed, &[image], "first ways out near the doubts last");
    }
    // With both: seed 1 image 224 (two strands twisted three times round each other in a
    // small loop).
    bench_exact(1, &[224], "bending first and first ways out last");
    // With the first ways out near one doubt alone taken last: seed 3 image 53.
    bench_exact(3, &[53], "first ways out near one doubt last");
}

#[test]
fn vision_rendered_band_crossed_twice_is_woven_through_its_lifts() {
    // Seed 12 image 59: two strands side by side, crossing at each end of where they touch.
    // The tracker's two passes through the merged band cannot cross twice; the depth shows
    // both crossings, and the passes are woven through them.
    bench_exact(12, &[59], "band woven through its lifts");
}

#[test]
fn vision_rendered_way_out_along_traced_rope_is_looked_past() {
    // Seed 6 image 42: a small loop hung off both ends of a band; the way out of the band's
    // second pass was the waist of the crossing at its end, on the first pass's rope, and the
    // loop was never traced. Seeds 7 (16, 59), 8 (69), 9 (43, 49, 185), 3 (122), 5 (114), 6
    // (71): the same, or a way out along traced rope taken before a fresh one at one radius.
    for (seed, image) in [
        (6, 42),
        (7, 16),
        (7, 59),
        (8, 69),
        (9, 43),
        (9, 49),
        (9, 185),
        (3, 122),
        (5, 114),
        (6, 71),
    ] {
        bench_exact(seed, &[image], "way out along traced rope looked past");
    }
    // Seed 10 image 24: the second pass of a band whose strands overlap runs along the first
    // (its way out there is the right one, taken when nothing farther is found).
    bench_exact(10, &[24], "way out along traced rope, nothing farther");
}

#[test]
fn vision_rendered_end_just_short_of_a_lift_on_a_strand_crosses_it() {
    // Seed 16 image 109: the free end stops on another strand, its tip at that strand's
    // midline; the tracker ended it where the strands merged, short of crossing, and the
    // depth showed it lying across. The end is carried on across the lift.
    bench_exact(16, &[109], "end carried across the lift ahead of it");
}

#[test]
fn vision_rendered_way_out_back_along_the_standing_part_is_no_way_out() {
    // Seeds 16 image 110 and 18 image 145: the free end passes under a strand just in from
    // the border and ends there. Looking past that blob, the tracker found the standing part
    // a few pixels from the border and took it back out of the image: the rope traced there
    // runs the other way, but only along the track's first piece (border to a width in),
    // longer than the rope is wide, whose far end is what the check measured to.
    for (seed, image) in [(16, 110), (18, 145)] {
        bench_exact(seed, &[image], "end under a strand near the border");
    }
}

#[test]
fn vision_rendered_blob_with_a_way_out_left_is_gone_back_to_before_one_nearer() {
    // Seed 16 image 195 (a small loop whose crossing is shallow), seed 14 image 22, seed 3
    // image 96 and seed 5 image 33: the track left rope untraced past two blobs about equally
    // near it. Going back to the nearer one, which had only looking past it again or ending
    // the rope there left, dropped the farther one's untaken way out, the right one.
    for (seed, image) in [(16, 195), (14, 22), (3, 96), (5, 33)] {
        bench_exact(
            seed,
            &[image],
            "way out left at a blob just past a nearer one",
        );
    }
}

#[test]
fn vision_rendered_other_start_is_tried_when_the_first_gives_a_track_still_doubted() {
    // Seed 1 image 472 and seed 5 image 161: the first start at the border gives whole
    // tracks the depth doubts, and only the other start (the border's uncut section, or
    // one further in) gives the rope as it lies; a whole track still doubted is no reason
    // not to try it.
    for (seed, image) in [(1, 472), (5, 161)] {
        bench_exact(
            seed,
            &[image],
            "other start tried past a doubted whole track",
        );
    }
}

#[test]
fn vision_rendered_free_end_stopped_beside_a_strand_is_carried_across_it() {
    // A free end lying just past a strand shows as a T, and the tracker ends it where it
    // merges with the strand, beside it; drawn on straight it would run along the strand and
    // never cross. It is carried towards the lift no crossing explains instead, across the
    // strand, and the touch there is that crossing, no doubt (before, the track that turned
    // off the strand into the end's arm and traced the rope the other way round was taken:
    // the same crossings, every over/under read the other way). Seeds 19 image 26, 24 image
    // 104 and 25 image 53.
    for (seed, image) in [(19, 26), (24, 104), (25, 53)] {
        bench_exact(seed, &[image], "free end just past a strand");
    }
}

#[test]
fn vision_rendered_track_that_bends_as_no_rope_does_is_searched_past() {
    // A free end abutting a strand shows as a T. Turning off the strand into the end's arm
    // and tracing the rope from there the other way round covers the rope and makes the
    // same crossings, with the over/unders of the part traced backwards read the other way;
    // the depth finds nothing wrong with it, but it turns by 90° and more within two widths
    // at the T, which no rope does. That bend is a doubt, and the search goes on to the track
    // that runs straight through. Seeds 18 image 121 and 9 image 159 (T ends), 17 image 160.
    bench_exact(18, &[121], "a T at a free end");
    bench_exact(9, &[159], "a T at a free end");
    bench_exact(17, &[160], "a sharp bend in the first whole track");
}

#[test]
fn vision_rendered_limp_over_strand_is_read_from_where_it_leaves_the_other() {
    // Soft and stiff ropes crossing at a shallow angle: the strands part a couple of widths
    // out, where the over strand is back on the table, and both strands' mean depths read
    // the table. The over strand's first samples still show its lift while the under strand
    // lies flat, and that decides (before, the intensity did, wrongly). Seeds 16 image 98
    // and 28 image 122.
    bench_exact(16, &[98], "a limp over strand");
    bench_exact(28, &[122], "a limp over strand");
}

#[test]
fn vision_rendered_track_the_depth_still_doubts_is_reported() {
    // Seed 22 image 103: a free end tucked under a strand, where the search finds no track
    // whose crossings all agree with the depth. The graph is the closest found, and the
    // warning says so and where, so a user knows to check the crossings there.
    let s = bench_sample(22, 103);
    let cal = Calibration::from_camera(&s.camera);
    let t = vision::trace(&s.rgb, Some(&s.depth), &cal).expect("a trace");
    let w = t
        .warnings
        .iter()
        .find(|w| w.contains("still in doubt"))
        .unwrap_or_else(|| panic!("no doubt reported: {:?}", t.warnings));
    // The doubt is where the free end meets the strand, about (543, 425).
    let at = w
        .split("first near (")
        .nth(1)
        .and_then(|r| r.split(')').next());
    let xy: Vec<f64> = at
        .map(|r| r.split(", ").filter_map(|v| v.parse().ok()).collect())
        .unwrap_or_default();
    assert!(
        xy.len() == 2 && (xy[0] - 543.0).hypot(xy[1] - 425.0) < 15.0,
        "{w}"
    );
}

#[test]
fn vision_rendered_band_that_measures_as_one_strand_is_looked_past() {
    // Seed 28 image 168: a thin soft rope (4 px) whose loop comes back into a band it made
    // with the rope's first pass (two crossings a few widths apart). The merged band there
    // measures as one clean strand, so the first look past the blob takes it, and it runs
    // along the pass traced before; looking again from farther out found the same section
    // and the rope was ended inside the blob, leaving a fifth of it untraced. The second
    // look now goes on past the ways out already taken, to the loop's side leaving the band.
    bench_exact(28, &[168], "a band that measures as one strand");
}

#[test]
fn vision_rendered_second_look_goes_on_past_ways_out_already_taken() {
    // Benchmark images where every way out the second look past a blob found at its first
    // radius had been taken already (a hop still inside merged strands, or the strand traced
    // before), so going back there ended the rope inside the blob and the track was wrong.
    // The look now goes on outwards, past those, to a way out not taken yet.
    bench_exact(8, &[70], "second look goes on outwards");
    bench_exact(21, &[114], "second look goes on outwards");
    bench_exact(22, &[12], "second look goes on outwards");
    bench_exact(23, &[67], "second look goes on outwards");
}

#[test]
fn vision_rendered_rope_along_the_border_is_tracked_the_way_it_comes_in() {
    // Seed 33 image 170: the rope runs along the top edge for a few widths, a sliver of it in
    // the image, before it turns in. The start pointed along the border the way the rope
    // leaves the image, and that track ended at once; a start a few widths in then took a
    // strand farther down. The other way along the border is now tried as well.
    bench_exact(33, &[170], "rope along the border");
}
