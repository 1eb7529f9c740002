//! Where a depth image shows rope lying on rope: the crossings, found without tracing.
//!
//! A rope lying on the table stands one diameter above it; where one strand passes over
//! another its crest stands about two. So the patches of rope more than a diameter and a half
//! above the table are the crossings, one patch each (on every rendered benchmark image of
//! seed 1 the patches and the true crossings pair off one to one, within a width and a half).
//! The tracker uses them to judge a finished track: a crossing the midline makes where no
//! strand is lifted is two strands touching, and a lifted patch the midline does not cross
//! at is a crossing it passed as a touch (see [`unexplained`] and `Tracker::judge`).
//!
//! The table is a plane fitted to the depth of the background (a camera looking down at a
//! slant sees the table's depth change across the image); a diameter is the upper quartile of
//! the rope's height above it (the crest of a strand lying on the table: most rope does).

use super::over_under::DepthMap;
use crate::geometry::P2;
use nalgebra::{Matrix3, Vector3};

/// One patch of rope lying on rope.
#[derive(Clone, Debug, PartialEq)]
pub struct Lift {
    /// The patch's centroid.
    pub centre: P2,
    /// Its pixels: a shallow crossing's patch is long, and its centroid may lie a width or
    /// more from where the midlines cross (the traced midlines of a shallow crossing may meet
    /// two widths off its patch: their curves through the merged strands are drawn, not
    /// measured).
    pub pixels: Vec<P2>,
}

impl Lift {
    /// Distance (px) from `p` to the nearest pixel of the patch.
    pub fn distance(&self, p: P2) -> f64 {
        self.pixels
            .iter()
            .map(|q| (q - p).norm_squared())
            .fold(f64::INFINITY, f64::min)
            .sqrt()
    }
}

/// Grid step (px) of the samples the table and the diameter are estimated from.
const STEP: usize = 8;

/// Height (rope diameters) above which rope is lying on rope.
const LIFTED: f64 = 1.5;

/// The patches of rope lifted onto other rope (pixels, their centres at integer
/// coordinates), each at least `min_area` pixels. `rope(x, y)` tells whether pixel (x, y) is
/// rope. `None` when the depth gives no table plane or rope height to judge by: then no
/// crossing can be asked of a track (where `Some(vec![])` says there are none).
pub fn lift_patches(
    depth: &DepthMap,
    rope: impl Fn(usize, usize) -> bool,
    min_area: f64,
) -> Option<Vec<Lift>> {
    let (w, h) = (depth.width, depth.height);
    let at = |x: usize, y: usize| depth.data[y * w + x];
    // The table: a least-squares plane z = a + b·x + c·y through the background samples,
    // fitted twice (the second time without samples far off the first plane: rope the
    // threshold missed, sensor dropouts).
    let (mut background, mut on_rope) = (Vec::new(), Vec::new());
    for y in (0..h).step_by(STEP) {
        for x in (0..w).step_by(STEP) {
            let z = at(x, y);
            if z.is_finite() {
                let sample = (x as f64, y as f64, z as f64);
                if rope(x, y) {
                    on_rope.push(sample);
                } else {
                    background.push(sample);
                }
            }
        }
    }
    let residual = |&(x, y, z): &(f64, f64, f64), p: &Vector3<f64>| {
        (z - p.dot(&Vector3::new(1.0, x, y))).abs()
    };
    let mut plane = fit_plane(&background)?;
    let residuals: Vec<f64> = background.iter().map(|s| residual(s, &plane)).collect();
    let mut sorted = residuals.clone();
    let spread = *sorted
        .select_nth_unstable_by(background.len() / 2, f64::total_cmp)
        .1;
    let kept: Vec<(f64, f64, f64)> = background
        .iter()
        .zip(&residuals)
        .filter(|(_, r)| **r <= 3.0 * spread + 1e-9)
        .map(|(s, _)| *s)
        .collect();
    if let Some(p) = fit_plane(&kept) {
        plane = p;
    }
    // Heights above the table (depth falls toward the camera).
    let mut rope_heights: Vec<f64> = on_rope
        .iter()
        .map(|&(x, y, z)| plane.dot(&Vector3::new(1.0, x, y)) - z)
        .collect();
    if rope_heights.len() < 8 {
        return None;
    }
    let upper_quartile = rope_heights.len() * 3 / 4;
    let diameter = *rope_heights
        .select_nth_unstable_by(upper_quartile, f64::total_cmp)
        .1;
    // A diameter lost in the table's own unevenness gives nothing to judge by.
    if !(diameter > 4.0 * spread && diameter > 0.0) {
        return None;
    }
    // Pixels lifted above a diameter and a half that are rope. The patches are looked for
    // on every other pixel of every other row (a patch is a width or so across, and the
    // least taken is half a width squared: never between the samples) and grown from there
    // pixel by pixel.
    let (a, b, c) = (plane[0] as f32, plane[1] as f32, plane[2] as f32);
    let rise = (LIFTED * diameter) as f32;
    // (A NaN compares false: no depth there.)
    let high = |x: usize, y: usize| at(x, y) < a + b * x as f32 + c * y as f32 - rise;
    let mut seen = vec![false; w * h];
    let mut patches = Vec::new();
    let mut stack = Vec::new();
    for y0 in (0..h).step_by(2) {
        for x0 in (0..w).step_by(2) {
            let k0 = y0 * w + x0;
            if !high(x0, y0) || seen[k0] || !rope(x0, y0) {
                continue;
            }
            seen[k0] = true;
            stack.push((x0, y0));
            let mut pixels = Vec::new();
            while let Some((px, py)) = stack.pop() {
                pixels.push(P2::new(px as f64, py as f64));
                for (qx, qy) in neighbours(px, py, w, h) {
                    let k = qy * w + qx;
                    if !seen[k] && high(qx, qy) && rope(qx, qy) {
                        seen[k] = true;
                        stack.push((qx, qy));
                    }
                }
            }
            if pixels.len() as f64 >= min_area {
                let sum = pixels.iter().fold(P2::origin(), |a, p| a + p.coords);
                let centre = P2::from(sum.coords / pixels.len() as f64);
                patches.push(Lift { centre, pixels });
            }
        }
    }
    Some(patches)
}

/// Where `crossings` and the patches disagree: each patch with no crossing within `near` px
/// of it (a crossing passed as two strands touching), then each crossing with no patch that
/// near (strands touching passed as a crossing). A patch explains one crossing, the nearest
/// pairs matched first: two crossings traced on one patch leave one unexplained.
pub fn unexplained(lifts: &[Lift], crossings: &[P2], near: f64) -> Vec<P2> {
    let (lift_met, crossing_met) = pair_off(lifts, crossings, near);
    let unmet_lifts = lifts
        .iter()
        .zip(&lift_met)
        .filter(|(_, met)| !**met)
        .map(|(l, _)| l.centre);
    let unmet_crossings = crossings
        .iter()
        .zip(&crossing_met)
        .filter(|(_, met)| !**met)
        .map(|(c, _)| *c);
    unmet_lifts.chain(unmet_crossings).collect()
}

/// Pairs lifts and crossings off one to one, nearest first, within `near` (px): whether
/// each lift, and each crossing, was paired.
pub fn pair_off(lifts: &[Lift], crossings: &[P2], near: f64) -> (Vec<bool>, Vec<bool>) {
    let mut pairs: Vec<(f64, usize, usize)> = lifts
        .iter()
        .enumerate()
        .flat_map(|(i, l)| {
            crossings
                .iter()
                .enumerate()
                .map(move |(j, &c)| (l.distance(c), i, j))
        })
        .filter(|p| p.0 < near)
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut lift_met = vec![false; lifts.len()];
    let mut crossing_met = vec![false; crossings.len()];
    for (_, i, j) in pairs {
        if !lift_met[i] && !crossing_met[j] {
            lift_met[i] = true;
            crossing_met[j] = true;
        }
    }
    (lift_met, crossing_met)
}

/// The 8-neighbours of (x, y) inside a `w`×`h` image.
fn neighbours(x: usize, y: usize, w: usize, h: usize) -> impl Iterator<Item = (usize, usize)> {
    (-1i64..=1)
        .flat_map(|dy| (-1i64..=1).map(move |dx| (dx, dy)))
        .filter(|&d| d != (0, 0))
        .map(move |(dx, dy)| (x as i64 + dx, y as i64 + dy))
        .filter(move |&(qx, qy)| qx >= 0 && qy >= 0 && qx < w as i64 && qy < h as i64)
        .map(|(qx, qy)| (qx as usize, qy as usize))
}

/// Least-squares plane z = a + b·x + c·y, as (a, b, c); `None` for fewer than three samples
/// or samples on a line.
fn fit_plane(samples: &[(f64, f64, f64)]) -> Option<Vector3<f64>> {
    if samples.len() < 3 {
        return None;
    }
    let mut ata = Matrix3::zeros();
    let mut atb = Vector3::zeros();
    for &(x, y, z) in samples {
        let r = Vector3::new(1.0, x, y);
        ata += r * r.transpose();
        atb += r * z;
    }
    ata.cholesky().map(|c| c.solve(&atb))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tilted table with two strands, one lying across the other.
    #[test]
    fn the_patch_where_one_strand_lies_on_another_is_found_on_a_tilted_table() {
        let (w, h) = (120, 90);
        let diameter = 0.006f32;
        let table = |x: usize, y: usize| 1.5 + 0.0004 * x as f32 - 0.0002 * y as f32;
        let on_h = |y: usize| (40..47).contains(&y);
        let on_v = |x: usize| (60..67).contains(&x);
        let mut data = vec![0f32; w * h];
        for y in 0..h {
            for x in 0..w {
                let mut z = table(x, y);
                if on_h(y) || on_v(x) {
                    z -= diameter;
                }
                if on_h(y) && on_v(x) {
                    z -= diameter;
                }
                data[y * w + x] = z;
            }
        }
        let depth = DepthMap {
            width: w,
            height: h,
            data,
        };
        let patches = lift_patches(&depth, |x, y| on_h(y) || on_v(x), 10.0).unwrap();
        assert_eq!(patches.len(), 1, "{patches:?}");
        assert!(
            (patches[0].centre - P2::new(63.0, 43.0)).norm() < 0.6,
            "{:?}",
            patches[0].centre
        );
        assert_eq!(patches[0].pixels.len(), 49);
        assert_eq!(patches[0].distance(P2::new(63.0, 50.0)), 4.0);
    }

    #[test]
    fn a_flat_depth_gives_nothing_to_judge_by() {
        let depth = DepthMap {
            width: 40,
            height: 30,
            data: vec![1.5; 1200],
        };
        assert_eq!(
            lift_patches(&depth, |x, _| (10..16).contains(&x), 4.0),
            None
        );
    }

    #[test]
    fn each_patch_explains_one_crossing_the_nearest_first() {
        let patch = |x: f64, y: f64| Lift {
            centre: P2::new(x, y),
            pixels: (-2..=2).map(|k| P2::new(x + k as f64, y)).collect(),
        };
        let lifts = [patch(10.0, 10.0), patch(60.0, 10.0)];
        // Two crossings traced on the first patch, none on the second.
        let crossings = [P2::new(11.0, 12.0), P2::new(15.0, 10.0)];
        assert_eq!(
            unexplained(&lifts, &crossings, 5.0),
            vec![P2::new(60.0, 10.0), P2::new(15.0, 10.0)]
        );
        // One on each: nothing to explain.
        let crossings = [P2::new(11.0, 12.0), P2::new(58.0, 13.0)];
        assert!(unexplained(&lifts, &crossings, 5.0).is_empty());
    }
}
