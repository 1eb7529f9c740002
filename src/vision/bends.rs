//! Bends too sharp for a rope: a check on a finished track.
//!
//! A rope lying on the table bends smoothly: on the rendered benchmark the true midline never
//! turns by more than 47° over two rope widths either side of a point (seeds 3, 18, 22 and 27,
//! 800 images), and a traced midline that follows it, bridged through crossings, by 53° at the
//! most away from the image border (60° beside it, where the midline is drawn on to the edge).
//! A track that turns by far more than that (72-118° on those seeds) has paired the arms of a
//! blob wrongly: most often at a free end abutting a strand (a T in the silhouette), where
//! turning off the strand into the end's arm and tracing the rope from there the other way
//! round covers the rope and makes the same crossings, with every over/under read the other
//! way.

use crate::geometry::P2;

/// Where `path` turns by more than `limit_deg` degrees between the chords `span` px of arc
/// back and `span` px on: the sharpest point of each such stretch, for the points `keep`
/// accepts (with the two chord ends).
pub fn sharp_bends(path: &[P2], span: f64, limit_deg: f64, keep: impl Fn(P2) -> bool) -> Vec<P2> {
    let n = path.len();
    if n < 3 || span <= 0.0 {
        return Vec::new();
    }
    let cum = super::arc_lengths(path);
    let acc = cum[n - 1];
    // The point `s` px of arc along, from the segment at or after `from` (both chord ends
    // only move forward as the point does).
    let at = |from: &mut usize, s: f64| {
        while *from + 2 < n && cum[*from + 1] < s {
            *from += 1;
        }
        let (a, b) = (cum[*from], cum[*from + 1]);
        let f = if b > a { (s - a) / (b - a) } else { 0.0 };
        path[*from] + (path[*from + 1] - path[*from]) * f.clamp(0.0, 1.0)
    };
    // A turn is sharper than the limit where the chords' cosine is below the limit's.
    let cos_limit = limit_deg.to_radians().cos();
    let (mut back, mut ahead) = (0usize, 0usize);
    let mut out = Vec::new();
    // The sharpest point (least cosine) of the stretch above the limit now being passed.
    let mut run: Option<(f64, P2, f64)> = None;
    for (k, &p) in path.iter().enumerate() {
        let s = cum[k];
        let mut cos = 1.0;
        if s >= span && s + span <= acc {
            let (a, b) = (at(&mut back, s - span), at(&mut ahead, s + span));
            let (u, v) = (p - a, b - p);
            let norms = u.norm() * v.norm();
            if norms > 1e-9 {
                let c = u.dot(&v) / norms;
                if c < cos_limit && keep(a) && keep(p) && keep(b) {
                    cos = c;
                }
            }
        }
        if cos < cos_limit {
            if run.is_none_or(|(c, _, _)| cos < c) {
                run = Some((cos, p, s));
            }
        } else if let Some((_, q, at_s)) = run
            && s - at_s > span
        {
            out.push(q);
            run = None;
        }
    }
    if let Some((_, q, _)) = run {
        out.push(q);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polyline(points: &[(f64, f64)], step: f64) -> Vec<P2> {
        let mut out = vec![P2::new(points[0].0, points[0].1)];
        for w in points.windows(2) {
            let (a, b) = (P2::new(w[0].0, w[0].1), P2::new(w[1].0, w[1].1));
            let n = ((b - a).norm() / step).ceil() as usize;
            for k in 1..=n {
                out.push(a + (b - a) * (k as f64 / n as f64));
            }
        }
        out
    }

    #[test]
    fn a_v_turn_is_found_once_where_it_turns() {
        // 120° at (100, 100), arms 60 px long; the rope 8 px wide, chords 16 px.
        let a = std::f64::consts::PI / 3.0;
        let v = polyline(
            &[
                (40.0, 100.0),
                (100.0, 100.0),
                (100.0 - 60.0 * a.cos(), 100.0 + 60.0 * a.sin()),
            ],
            1.0,
        );
        let bends = sharp_bends(&v, 16.0, 65.0, |_| true);
        assert_eq!(bends.len(), 1, "{bends:?}");
        assert!((bends[0] - P2::new(100.0, 100.0)).norm() < 2.0, "{bends:?}");
    }

    #[test]
    fn a_tight_loop_a_rope_can_make_is_no_bend() {
        // A circle of radius two widths (16 px) turns 57° over chords of two widths: under
        // the limit.
        let circle: Vec<P2> = (0..=400)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 400.0 * 1.8;
                P2::new(200.0 + 16.0 * t.cos(), 200.0 + 16.0 * t.sin())
            })
            .collect();
        assert!(sharp_bends(&circle, 16.0, 65.0, |_| true).is_empty());
    }

    #[test]
    fn a_bend_by_the_border_is_left_to_the_caller() {
        let v = polyline(&[(0.0, 40.0), (30.0, 40.0), (0.0, 70.0)], 1.0);
        assert_eq!(sharp_bends(&v, 10.0, 65.0, |_| true).len(), 1);
        assert!(sharp_bends(&v, 10.0, 65.0, |p| p.x > 40.0).is_empty());
    }
}
