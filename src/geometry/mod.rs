//! Plane and space geometry shared by every part: polylines with arc length, angles, and
//! segment intersection in the table plane (top-down projection).
//!
//! Table frame: origin at the table's centre, z up toward the camera, x to the image's right,
//! y to the image's top; metres and radians.

mod polyline;

pub use polyline::{Polyline, PolylinePoint};

use nalgebra::{Point2, Point3, Vector2};

/// A point in the table frame (metres).
pub type P3 = Point3<f64>;
/// A point in the table plane (metres) or an image (pixels).
pub type P2 = Point2<f64>;
/// A direction or displacement in the plane.
pub type V2 = Vector2<f64>;

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a % two_pi;
    if r <= -std::f64::consts::PI {
        r += two_pi;
    } else if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

/// The z component of the 2-D cross product `a × b`; positive when `b` is counterclockwise of `a`.
pub fn cross2(a: &V2, b: &V2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The heading of a plane vector, counterclockwise from +x, in (−π, π].
pub fn heading(v: &V2) -> f64 {
    v.y.atan2(v.x)
}

/// A unit vector at heading `a`.
pub fn unit(a: f64) -> V2 {
    V2::new(a.cos(), a.sin())
}

/// `x.floor()` as an integer, without a call: the default x86-64 target has no rounding
/// instruction, so `f64::floor` is a library routine, and vision floors every sample.
/// Values beyond the i64 range saturate, as `as` does.
#[inline]
pub fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}

/// `x.ceil()` as an integer, without a call (see [`floor_i64`]).
#[inline]
pub fn ceil_i64(x: f64) -> i64 {
    -floor_i64(-x)
}

/// `x.round()` (half away from zero) as an integer, without a call (see [`floor_i64`]): the
/// fraction left after truncating `|x|` is exact, so the halfway test is too.
#[inline]
pub fn round_i64(x: f64) -> i64 {
    let a = x.abs();
    let t = a as i64;
    let r = if a - t as f64 >= 0.5 { t + 1 } else { t };
    if x < 0.0 { -r } else { r }
}

/// Pairs of pieces `(i, j)`, `j ≥ i + 2`, of the polyline `pts` (piece `i` joins points `i` and
/// `i+1`) that share a cell of a uniform grid of `cell`-sized squares: every pair that can
/// intersect, sorted and each once. Sorts instead of a hash map (packed integers, then counting):
/// this runs on every knot graph and every traced image.
pub fn nearby_piece_pairs(pts: &[P2], cell: f64) -> Vec<(usize, usize)> {
    if pts.len() < 4 {
        return Vec::new();
    }
    let keys: Vec<(i64, i64)> = pts
        .iter()
        .map(|p| (floor_i64(p.x / cell), floor_i64(p.y / cell)))
        .collect();
    let (mut lo, mut hi) = (keys[0], keys[0]);
    for &(x, y) in &keys {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    // (cell, piece) entries sorted, so each cell's pieces come together in increasing order:
    // packed in one integer each (cells numbered row by row over the polyline's bounding box)
    // when they fit, which sorts several times faster than tuples.
    let n = pts.len() - 1;
    let (gw, gh) = (
        (hi.0 as i128 - lo.0 as i128 + 1) as u128,
        (hi.1 as i128 - lo.1 as i128 + 1) as u128,
    );
    let span = |i: usize| {
        let (a, b) = (keys[i], keys[i + 1]);
        (a.0.min(b.0)..=a.0.max(b.0), a.1.min(b.1)..=a.1.max(b.1))
    };
    let pairs_of = |run: &[usize], pairs: &mut Vec<(usize, usize)>| {
        for (k, &i) in run.iter().enumerate() {
            for &j in &run[k + 1..] {
                if j >= i + 2 {
                    pairs.push((i, j));
                }
            }
        }
    };
    let mut pairs = Vec::new();
    let mut run = Vec::new();
    if gw.checked_mul(gh).is_some_and(|c| c <= u32::MAX as u128) && n <= u32::MAX as usize {
        let gw = gw as u64;
        let mut cells: Vec<u64> = Vec::with_capacity(2 * pts.len());
        for i in 0..n {
            let (xs, ys) = span(i);
            for y in ys {
                for x in xs.clone() {
                    let c = (y - lo.1) as u64 * gw + (x - lo.0) as u64;
                    cells.push(c << 32 | i as u64);
                }
            }
        }
        cells.sort_unstable();
        for c in cells.chunk_by(|a, b| a >> 32 == b >> 32) {
            if c.len() >= 2 {
                run.clear();
                run.extend(c.iter().map(|e| (e & 0xffff_ffff) as usize));
                pairs_of(&run, &mut pairs);
            }
        }
    } else {
        let mut cells: Vec<(i64, i64, usize)> = Vec::with_capacity(2 * pts.len());
        for i in 0..n {
            let (xs, ys) = span(i);
            for x in xs {
                for y in ys.clone() {
                    cells.push((x, y, i));
                }
            }
        }
        cells.sort_unstable();
        for c in cells.chunk_by(|a, b| (a.0, a.1) == (b.0, b.1)) {
            run.clear();
            run.extend(c.iter().map(|e| e.2));
            pairs_of(&run, &mut pairs);
        }
    }
    sort_pairs(n, pairs)
}

/// Sorts and dedups pairs `(i, j)` with `i < n`: by counting on `i`, then each `i`'s few `j`s.
fn sort_pairs(n: usize, pairs: Vec<(usize, usize)>) -> Vec<(usize, usize)> {
    let mut start = vec![0usize; n + 1];
    for &(i, _) in &pairs {
        start[i + 1] += 1;
    }
    for i in 1..=n {
        start[i] += start[i - 1];
    }
    let mut fill = start.clone();
    let mut js = vec![0usize; pairs.len()];
    for &(i, j) in &pairs {
        js[fill[i]] = j;
        fill[i] += 1;
    }
    let mut out = Vec::with_capacity(pairs.len());
    for i in 0..n {
        let b = &mut js[start[i]..start[i + 1]];
        b.sort_unstable();
        let mut prev = usize::MAX;
        for &j in b.iter() {
            if j != prev {
                out.push((i, j));
                prev = j;
            }
        }
    }
    out
}

/// Distance from a point to a 2-D polyline (infinite when it has under two points).
pub fn distance_to_polyline(p: P2, line: &[P2]) -> f64 {
    let mut best = f64::INFINITY;
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let ab = b - a;
        let l2 = ab.norm_squared();
        let t = if l2 > 0.0 {
            ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        best = best.min((p - (a + ab * t)).norm_squared());
    }
    best.sqrt()
}

/// Where two closed plane segments `p0p1` and `q0q1` properly intersect, as parameters
/// `(s, t)` in [0, 1] along each. Collinear overlaps and parallel pieces return `None`: a
/// crossing of a rope is a transversal meeting, and touching end-to-end is handled by callers
/// that own the segment topology.
pub fn segment_intersection(p0: &P2, p1: &P2, q0: &P2, q1: &P2) -> Option<(f64, f64)> {
    let r = p1 - p0;
    let s = q1 - q0;
    let denom = cross2(&r, &s);
    let scale = r.norm() * s.norm();
    if scale == 0.0 || denom.abs() <= 1e-12 * scale {
        return None;
    }
    let qp = q0 - p0;
    let t = cross2(&qp, &s) / denom;
    let u = cross2(&qp, &r) / denom;
    if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
        Some((t, u))
    } else {
        None
    }
}

/// Projects a table point to the plane (drops z).
pub fn top(p: &P3) -> P2 {
    P2::new(p.x, p.y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn crossing_segments_meet_in_the_middle() {
        let hit = segment_intersection(
            &P2::new(-1.0, 0.0),
            &P2::new(1.0, 0.0),
            &P2::new(0.0, -1.0),
            &P2::new(0.0, 1.0),
        );
        let (s, t) = hit.expect("they cross");
        assert!((s - 0.5).abs() < 1e-12 && (t - 0.5).abs() < 1e-12);
    }

    #[test]
    fn parallel_and_collinear_segments_do_not_cross() {
        let a = P2::new(0.0, 0.0);
        let b = P2::new(1.0, 0.0);
        assert!(segment_intersection(&a, &b, &P2::new(0.0, 1e-9), &P2::new(1.0, 1e-9)).is_none());
        assert!(segment_intersection(&a, &b, &P2::new(0.5, 0.0), &P2::new(2.0, 0.0)).is_none());
    }

    #[test]
    fn floor_i64_is_floor_at_integers_and_below_zero() {
        for x in [0.0, -0.0, 1.0, -1.0, 2.5, -2.5, -1e-12, 639.999, -0.5] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
    }

    #[test]
    fn ceil_and_round_i64_at_integers_and_halves() {
        let nearly_half = 0.5f64.next_down();
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            -2.5,
            nearly_half,
            -nearly_half,
            1.0 + nearly_half,
            -1.0 - nearly_half,
            -1e-12,
            639.999,
            4503599627370497.0,
        ] {
            assert_eq!(ceil_i64(x), x.ceil() as i64, "{x}");
            assert_eq!(round_i64(x), x.round() as i64, "{x}");
        }
    }

    proptest! {
        #[test]
        fn nearby_pairs_contain_every_intersecting_pair(
            raw in proptest::collection::vec((0.0f64..50.0, 0.0f64..50.0), 4..40),
            cell in 0.5f64..20.0,
        ) {
            let pts: Vec<P2> = raw.iter().map(|&(x, y)| P2::new(x, y)).collect();
            let pairs = nearby_piece_pairs(&pts, cell);
            for i in 0..pts.len() - 1 {
                for j in i + 2..pts.len() - 1 {
                    if segment_intersection(&pts[i], &pts[i + 1], &pts[j], &pts[j + 1]).is_some() {
                        prop_assert!(pairs.binary_search(&(i, j)).is_ok(), "{i} {j}");
                    }
                }
            }
            prop_assert!(pairs.windows(2).all(|w| w[0] < w[1]));
            // Exactly the pairs whose cell rectangles overlap (each piece covers the cells of
            // its end points' bounding box), found by brute force.
            let k = |p: &P2| (floor_i64(p.x / cell), floor_i64(p.y / cell));
            let rect = |i: usize| {
                let (a, b) = (k(&pts[i]), k(&pts[i + 1]));
                (a.0.min(b.0), a.0.max(b.0), a.1.min(b.1), a.1.max(b.1))
            };
            let mut brute = Vec::new();
            for i in 0..pts.len() - 1 {
                for j in i + 2..pts.len() - 1 {
                    let (a, b) = (rect(i), rect(j));
                    if a.0 <= b.1 && b.0 <= a.1 && a.2 <= b.3 && b.2 <= a.3 {
                        brute.push((i, j));
                    }
                }
            }
            prop_assert_eq!(pairs, brute);
        }

        #[test]
        fn floor_i64_matches_floor(x in -1e12f64..1e12) {
            prop_assert_eq!(floor_i64(x), x.floor() as i64);
            prop_assert_eq!(ceil_i64(x), x.ceil() as i64);
            prop_assert_eq!(round_i64(x), x.round() as i64);
        }

        #[test]
        fn wrapped_angles_stay_in_range_and_keep_direction(a in -100.0f64..100.0) {
            let w = wrap_angle(a);
            prop_assert!(w > -std::f64::consts::PI - 1e-12 && w <= std::f64::consts::PI + 1e-12);
            prop_assert!((w.cos() - a.cos()).abs() < 1e-9 && (w.sin() - a.sin()).abs() < 1e-9);
        }
    }
}
