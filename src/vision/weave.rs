//! Weaving a midline through the crossings of a band that the depth image shows.
//!
//! Where two strands lie side by side for a while (a band) and cross inside it, their
//! silhouettes merge into one blob, and the tracker draws both passes through it as smooth
//! curves from the ways in to the ways out. Such curves cross each other at most once, so a
//! band that the rope crosses twice (a twist, or a crossing at each end of a loop lying
//! against a strand) gets no crossing, and one crossed three times gets one. The ways in and
//! out are right (two crossings or none leave each strand on its own side); what is missing
//! is the pair of crossings between. The depth image shows them as lifted patches the
//! midline does not cross at ([`super::lifts`]). Where two such patches lie on the same two
//! passes, and the passes run side by side from one patch to the other, the passes' stretches
//! between the patches are swapped: each pass then changes sides at one patch and back at the
//! other, which is what the two strands do.

use super::lifts::{self, Lift};
use super::{Intersection, arc_lengths, self_intersections};
use crate::geometry::{P2, V2};

/// How near (widths) a crossing must be to a lift to explain it, as the tracker's judge has it.
const EXPLAINS: f64 = 2.5;

/// How near (widths) a pass comes to a lift to run through it.
const THROUGH: f64 = 1.2;

/// How far apart (widths) the passes of a band may lie (centre to centre) and still run
/// side by side.
const SIDE_BY_SIDE: f64 = 2.0;

/// Swaps the stretches of two passes between pairs of lifts no crossing explains, where
/// both passes run through both lifts side by side (see the module's note); a swap is kept
/// only where it gives the midline a crossing at each of the two lifts and no other new one.
/// `lifts` are in the depth's pixels (centres at integers), `path` in image pixels (a pixel's
/// centre at +½); `xs` are the path's self-intersections, returned for the path as left;
/// the lifts woven through (image pixels) are added to `woven`.
pub fn weave(
    path: &mut Vec<P2>,
    width: f64,
    mut xs: Vec<Intersection>,
    lifts: &[Lift],
    woven: &mut Vec<P2>,
) -> Vec<Intersection> {
    let half = V2::new(0.5, 0.5);
    let near = EXPLAINS * width;
    // Each pair of lifts is tried once: a swap refused is not tried again.
    let mut tried: Vec<(usize, usize)> = Vec::new();
    for _ in 0..4 {
        let points: Vec<P2> = xs.iter().map(|x| x.2 - half).collect();
        let (met, _) = lifts::pair_off(lifts, &points, near);
        let unmet: Vec<usize> = (0..lifts.len()).filter(|&i| !met[i]).collect();
        if unmet.len() < 2 {
            return xs;
        }
        let cum = arc_lengths(path);
        let mut accepted = None;
        'pairs: for (k, &a) in unmet.iter().enumerate() {
            for &b in &unmet[k + 1..] {
                if tried.contains(&(a, b)) {
                    continue;
                }
                tried.push((a, b));
                let (pa, pb) = (lifts[a].centre + half, lifts[b].centre + half);
                let gap = (pb - pa).norm();
                if gap < 2.0 * width || gap > 16.0 * width {
                    continue;
                }
                let Some(swapped) = swap(path, &cum, width, pa, pb) else {
                    continue;
                };
                let ys = self_intersections(&swapped);
                let points: Vec<P2> = ys.iter().map(|x| x.2 - half).collect();
                let (met_after, _) = lifts::pair_off(lifts, &points, near);
                if ys.len() == xs.len() + 2 && met_after[a] && met_after[b] {
                    woven.extend([pa, pb]);
                    accepted = Some((swapped, ys));
                    break 'pairs;
                }
            }
        }
        match accepted {
            Some((p, ys)) => {
                *path = p;
                xs = ys;
            }
            None => return xs,
        }
    }
    xs
}

/// Carries the free end on through a lift no crossing explains just ahead of it, to cross
/// the strand there. A rope ending on another strand, or tucked under it, merges with it in
/// the silhouette, and the tracker ends the midline where the strands merge (or `end_off_strands`
/// pulls it back to there); the depth shows whether the end lies on or under the strand, as a
/// lift where the two cross. Where such a lift lies within two widths ahead of the end, on
/// another pass of the midline (one running within a width of it, more than three widths of
/// arc back), the end is drawn on straight until it crosses that pass, and a third of a width
/// beyond (the pass met within two and a half widths); kept only where that gives one new
/// crossing, at the lift.
pub fn end_through_lift(
    path: &mut Vec<P2>,
    width: f64,
    xs: Vec<Intersection>,
    lifts: &[Lift],
) -> Vec<Intersection> {
    let half = V2::new(0.5, 0.5);
    let near = EXPLAINS * width;
    let n = path.len();
    if n < 4 {
        return xs;
    }
    let cum = arc_lengths(path);
    let total = cum[n - 1];
    let end = path[n - 1];
    let back = cum.partition_point(|&c| c < total - width).min(n - 2);
    let dir = end - path[back];
    if dir.norm() < 1e-9 {
        return xs;
    }
    let dir = dir / dir.norm();
    let points: Vec<P2> = xs.iter().map(|x| x.2 - half).collect();
    let (met, _) = lifts::pair_off(lifts, &points, near);
    let earlier = cum.partition_point(|&c| c < total - 3.0 * width);
    for (i, lift) in lifts.iter().enumerate() {
        let c = lift.centre + half;
        let v = c - end;
        if met[i] || v.norm() > 2.0 * width || v.dot(&dir) < -0.5 * width {
            continue;
        }
        let on_other = path[..earlier]
            .iter()
            .any(|q| (q - c).norm() < THROUGH * width);
        if !on_other {
            continue;
        }
        // Where the end drawn on straight first crosses the midline (before its last
        // piece), then a third of a width more; or, where it runs past the strand beside
        // it (a tip curling under it), drawn on towards the lift instead, if that turns it
        // by 35° at the most.
        let toward = v / v.norm();
        for heading in [dir, toward] {
            if heading.dot(&dir) < TOWARD_COS {
                continue;
            }
            let reach = 2.5 * width;
            let far = end + heading * reach;
            let first = path[..n - 2]
                .windows(2)
                .filter_map(|s| crate::geometry::segment_intersection(&end, &far, &s[0], &s[1]))
                .map(|(t, _)| t * reach)
                .filter(|&t| t > 1e-9)
                .reduce(f64::min);
            let Some(t) = first else { continue };
            let mut longer = path.clone();
            longer.push(end + heading * (t + width / 3.0));
            let ys = self_intersections(&longer);
            let points: Vec<P2> = ys.iter().map(|x| x.2 - half).collect();
            let (met_after, _) = lifts::pair_off(lifts, &points, near);
            if ys.len() == xs.len() + 1 && met_after[i] {
                *path = longer;
                return ys;
            }
        }
    }
    xs
}

/// The cosine of the most an end carried towards a lift may turn from its own direction (35°).
const TOWARD_COS: f64 = 0.819;

/// The passes of `path` through the disc of `radius` about `c`: the index of each pass's
/// point nearest `c` (passes more than two radii of arc apart are separate).
fn passes(path: &[P2], cum: &[f64], c: P2, radius: f64) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::new();
    let mut last_arc = f64::NEG_INFINITY;
    for (k, p) in path.iter().enumerate() {
        let d = (p - c).norm();
        if d > radius {
            continue;
        }
        if cum[k] - last_arc > 2.0 * radius || out.is_empty() {
            out.push(k);
        } else if let Some(best) = out.last_mut()
            && d < (path[*best] - c).norm()
        {
            *best = k;
        }
        last_arc = cum[k];
    }
    out
}

/// `path` with the stretches of its two passes between `pa` and `pb` swapped, where exactly
/// two passes run through each, each joins one at `pa` to one at `pb` directly (arc little
/// more than the distance), the two stretches are disjoint and lie side by side.
fn swap(path: &[P2], cum: &[f64], width: f64, pa: P2, pb: P2) -> Option<Vec<P2>> {
    let at_a = passes(path, cum, pa, THROUGH * width);
    let at_b = passes(path, cum, pb, THROUGH * width);
    if at_a.len() != 2 || at_b.len() != 2 {
        return None;
    }
    let gap = (pb - pa).norm();
    let direct = |i: usize, j: usize| (cum[i] - cum[j]).abs() <= 1.5 * gap + 2.0 * width;
    // Each pass at `pa` with the pass at `pb` its stretch reaches.
    let (s, t) = if direct(at_a[0], at_b[0]) && direct(at_a[1], at_b[1]) {
        ((at_a[0], at_b[0]), (at_a[1], at_b[1]))
    } else if direct(at_a[0], at_b[1]) && direct(at_a[1], at_b[0]) {
        ((at_a[0], at_b[1]), (at_a[1], at_b[0]))
    } else {
        return None;
    };
    let span = |(i, j): (usize, usize)| (i.min(j), i.max(j));
    let (mut first, mut second) = (span(s), span(t));
    let (mut first_from_a, mut second_from_a) = (s.0 < s.1, t.0 < t.1);
    if first.0 > second.0 {
        std::mem::swap(&mut first, &mut second);
        std::mem::swap(&mut first_from_a, &mut second_from_a);
    }
    if first.1 >= second.0 || first.1 <= first.0 + 1 || second.1 <= second.0 + 1 {
        return None;
    }
    let one = &path[first.0..=first.1];
    let two = &path[second.0..=second.1];
    let beside = |a: &[P2], b: &[P2]| {
        a.iter().all(|p| {
            b.iter()
                .map(|q| (q - p).norm())
                .fold(f64::INFINITY, f64::min)
                <= SIDE_BY_SIDE * width
        })
    };
    if !beside(one, two) || !beside(two, one) {
        return None;
    }
    // Each stretch takes the other's points, run the way it runs itself.
    let oriented = |src: &[P2], same: bool| -> Vec<P2> {
        if same {
            src.to_vec()
        } else {
            src.iter().rev().copied().collect()
        }
    };
    let same = first_from_a == second_from_a;
    let mut out = Vec::with_capacity(path.len());
    out.extend_from_slice(&path[..first.0]);
    out.extend(oriented(two, same));
    out.extend_from_slice(&path[first.1 + 1..second.0]);
    out.extend(oriented(one, same));
    out.extend_from_slice(&path[second.1 + 1..]);
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A patch of lifted pixels, a disc of radius 2 about `c` (depth pixels).
    fn lift_at(c: P2) -> Lift {
        let pixels = (-2..=2)
            .flat_map(|dy| (-2..=2).map(move |dx| V2::new(dx as f64, dy as f64)))
            .filter(|o| o.norm() <= 2.0)
            .map(|o| c + o)
            .collect();
        Lift { centre: c, pixels }
    }

    /// A path along y = 0.5 from x = 0 to 100, turning round a loop out to x = 160, and back
    /// along y = 6.5 (a band 6 px across between x = 20 and 100, the passes a width apart).
    fn band() -> Vec<P2> {
        let mut path: Vec<P2> = (0..=100).map(|x| P2::new(x as f64, 0.5)).collect();
        // Round a loop out to x = 130 and back to (100, 6.5), crossing nothing.
        for k in 1..60 {
            let a = std::f64::consts::PI * (k as f64 / 60.0);
            path.push(P2::new(
                100.0 + 30.0 * a.sin(),
                3.5 - 3.0 * a.cos() - 27.0 * a.sin(),
            ));
        }
        path.extend((0..=100).rev().map(|x| P2::new(x as f64, 6.5)));
        path
    }

    #[test]
    fn two_lifts_in_a_band_give_two_crossings_where_the_lifts_are() {
        let mut path = band();
        let xs = self_intersections(&path);
        assert!(
            xs.is_empty(),
            "the band's passes must not cross before: {xs:?}"
        );
        let lifts = [lift_at(P2::new(30.0, 3.0)), lift_at(P2::new(70.0, 3.0))];
        let mut woven = Vec::new();
        let xs = weave(&mut path, 6.0, xs, &lifts, &mut woven);
        assert_eq!(xs.len(), 2, "{xs:?}");
        for (x, l) in xs.iter().zip(&lifts) {
            assert!(
                (x.2 - (l.centre + V2::new(0.5, 0.5))).norm() < 3.0,
                "crossing at {:?}, lift at {:?}",
                x.2,
                l.centre
            );
        }
        assert_eq!(woven.len(), 2);
        // The ends stay where they were, and each pass keeps to the band.
        assert_eq!(path[0], P2::new(0.0, 0.5));
        assert_eq!(*path.last().unwrap(), P2::new(0.0, 6.5));
        assert!(path.iter().all(|p| p.x >= 0.0 && p.y <= 7.0));
    }

    /// Along y = 0.5 to x = 100, up, back left at y = 40.5, and down x = 50.5 to end
    /// `short` px above the first strand.
    fn end_above_a_strand(short: f64) -> Vec<P2> {
        let mut path: Vec<P2> = (0..=100).map(|x| P2::new(x as f64, 0.5)).collect();
        path.extend((1..=40).map(|y| P2::new(100.0, 0.5 + y as f64)));
        path.extend((50..100).rev().map(|x| P2::new(x as f64 + 0.5, 40.5)));
        let end_y = 0.5 + short;
        let steps = (40.5 - end_y).round() as usize;
        path.extend(
            (1..=steps).map(|k| P2::new(50.5, 40.5 - (40.5 - end_y) * k as f64 / steps as f64)),
        );
        path
    }

    #[test]
    fn an_end_short_of_a_lift_on_a_strand_is_carried_across_it() {
        let mut path = end_above_a_strand(3.0);
        let xs = self_intersections(&path);
        assert!(xs.is_empty());
        let lifts = [lift_at(P2::new(50.0, 0.0))];
        let xs = end_through_lift(&mut path, 6.0, xs, &lifts);
        assert_eq!(xs.len(), 1, "{xs:?}");
        assert!((xs[0].2 - P2::new(50.5, 0.5)).norm() < 1.0, "{:?}", xs[0].2);
        // A third of a width past the strand's midline, straight on.
        let tip = *path.last().unwrap();
        assert!(
            (tip.x - 50.5).abs() < 1e-9 && (tip.y - (0.5 - 2.0)).abs() < 0.6,
            "{tip:?}"
        );
    }

    #[test]
    fn an_end_running_beside_a_strand_is_carried_towards_the_lift_across_it() {
        // Along y = 0.5 to x = 100, up, back left at y = 40.5 to x = 40.5, down to y = 5.5
        // and right along y = 5.5 to x = 60.5: the end runs beside the first strand, a width
        // above it, and the lift (the tip curled under it) lies ahead to its right: drawn on
        // straight, the end would never cross the strand.
        let mut path: Vec<P2> = (0..=100).map(|x| P2::new(x as f64, 0.5)).collect();
        path.extend((1..=40).map(|y| P2::new(100.0, 0.5 + y as f64)));
        path.extend((40..100).rev().map(|x| P2::new(x as f64 + 0.5, 40.5)));
        path.extend((6..40).rev().map(|y| P2::new(40.5, y as f64 + 0.5)));
        path.extend((41..=60).map(|x| P2::new(x as f64 + 0.5, 5.5)));
        let xs = self_intersections(&path);
        assert!(xs.is_empty(), "{xs:?}");
        let before = path.clone();
        // Ahead 45° to the right: too sharp a turn for the end to have taken.
        let sharp = end_through_lift(&mut path, 6.0, xs.clone(), &[lift_at(P2::new(65.0, 0.0))]);
        assert!(sharp.is_empty(), "{sharp:?}");
        assert_eq!(path, before);
        // Ahead 30° to the right.
        let lifts = [lift_at(P2::new(69.0, 0.0))];
        let xs = end_through_lift(&mut path, 6.0, xs, &lifts);
        assert_eq!(xs.len(), 1, "{xs:?}");
        assert!((xs[0].2 - P2::new(69.5, 0.5)).norm() < 1.5, "{:?}", xs[0].2);
        // A third of a width past the strand's midline, towards the lift.
        let tip = *path.last().unwrap();
        assert!(tip.y < 0.5 && tip.y > -2.0 && tip.x > 69.5, "{tip:?}");
    }

    #[test]
    fn an_end_is_not_carried_to_a_lift_off_the_strands_or_one_explained() {
        // A lift beside the end, on no other pass of the midline.
        let mut path = end_above_a_strand(3.0);
        let before = path.clone();
        let xs = end_through_lift(&mut path, 6.0, Vec::new(), &[lift_at(P2::new(56.0, 8.0))]);
        assert!(xs.is_empty());
        assert_eq!(path, before);
        // A lift a crossing already explains.
        let mut path = end_above_a_strand(-2.75);
        let xs = self_intersections(&path);
        assert_eq!(xs.len(), 1);
        let before = path.clone();
        let xs = end_through_lift(&mut path, 6.0, xs, &[lift_at(P2::new(50.0, 0.0))]);
        assert_eq!(xs.len(), 1);
        assert_eq!(path, before);
    }

    #[test]
    fn no_weave_where_one_pass_alone_runs_through_a_lift() {
        let mut path = band();
        let before = path.clone();
        let xs = self_intersections(&path);
        // The second lift is on the loop, which one pass alone runs through.
        let lifts = [lift_at(P2::new(30.0, 3.0)), lift_at(P2::new(129.5, -23.5))];
        let mut woven = Vec::new();
        let xs = weave(&mut path, 6.0, xs, &lifts, &mut woven);
        assert!(xs.is_empty());
        assert!(woven.is_empty());
        assert_eq!(path, before);
    }

    #[test]
    fn no_weave_where_the_passes_part_between_the_lifts() {
        // Two passes a width apart at x = 30 and at x = 70 that bow 20 px apart between.
        let bow = |x: f64| {
            if (35.0..=65.0).contains(&x) {
                20.0
            } else {
                0.0
            }
        };
        let mut path: Vec<P2> = (0..=100)
            .map(|x| P2::new(x as f64, 0.5 - bow(x as f64)))
            .collect();
        for k in 1..60 {
            let a = std::f64::consts::PI * (k as f64 / 60.0);
            path.push(P2::new(
                100.0 + 30.0 * a.sin(),
                3.5 - 3.0 * a.cos() - 27.0 * a.sin(),
            ));
        }
        path.extend(
            (0..=100)
                .rev()
                .map(|x| P2::new(x as f64, 6.5 + bow(x as f64))),
        );
        let xs = self_intersections(&path);
        let lifts = [lift_at(P2::new(30.0, 3.0)), lift_at(P2::new(70.0, 3.0))];
        let mut woven = Vec::new();
        let xs = weave(&mut path, 6.0, xs, &lifts, &mut woven);
        assert!(xs.is_empty());
        assert!(woven.is_empty());
    }
}
