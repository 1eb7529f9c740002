//! Closing an open rope into a knot diagram.
//!
//! The two ends are joined by a straight chord (in the top-down projection) from the free end
//! back to the standing end, lifted above everything (*over*) or pushed below it (*under*).
//! Because the chord crosses every strand it meets on the same side, its route does not change
//! the knot type, so a chord is as good as any arc that stays above (or below) the rope.
//! The chord's crossings are found with exact side tests: a rope vertex exactly on the chord's
//! line counts as being on its left, so a strand touching the chord is never half counted.

use super::pd::{Diagram, PdError};
use crate::geometry::{cross2, top};
use crate::knot::KnotGraph;
use serde::Serialize;

/// Which way the ends are joined.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Closure {
    /// Ends lifted and joined above everything: the closing arc crosses over every strand.
    Over,
    /// Ends joined below everything: the closing arc crosses under every strand.
    Under,
}

impl Closure {
    pub fn as_str(&self) -> &'static str {
        match self {
            Closure::Over => "over",
            Closure::Under => "under",
        }
    }
}

/// The closed diagram of an open rope, and how many crossings the chord added.
pub fn close(graph: &KnotGraph, closure: Closure) -> Result<(Diagram, usize), PdError> {
    let pts = graph.centerline.points();
    let cum = graph.centerline.cumulative();
    // Rope passages: (arc length, crossing id, over, sign).
    let mut rope: Vec<(f64, usize, bool, i8)> = graph
        .passages
        .iter()
        .map(|p| (p.arc_length, p.crossing, p.over, p.sign))
        .collect();
    let mut next_id = graph.crossings.len() + 1;
    // Chord passages: (parameter from the free end, crossing id, sign).
    let mut chord: Vec<(f64, usize, i8)> = Vec::new();
    if pts.len() >= 2 {
        let f = top(&pts[pts.len() - 1]);
        let s = top(&pts[0]);
        let d = s - f;
        let len2 = d.norm_squared();
        if len2 > 0.0 {
            let side = |p: &crate::geometry::P2| cross2(&d, &(p - f)) >= 0.0;
            for i in 0..pts.len() - 1 {
                let (a, b) = (top(&pts[i]), top(&pts[i + 1]));
                if side(&a) == side(&b) {
                    continue;
                }
                let ca = cross2(&d, &(a - f));
                let cb = cross2(&d, &(b - f));
                let u = if ca == cb { 0.0 } else { ca / (ca - cb) };
                let at = a + (b - a) * u;
                let t = (at - f).dot(&d) / len2;
                // Strictly inside the chord: its ends are the rope's ends, not crossings.
                if !(t > 1e-12 && t < 1.0 - 1e-12) {
                    continue;
                }
                let r = b - a;
                let (o, un) = match closure {
                    Closure::Over => (d, r),
                    Closure::Under => (r, d),
                };
                let sign: i8 = if cross2(&o, &un) > 0.0 { 1 } else { -1 };
                let id = next_id;
                next_id += 1;
                let arc = cum[i] + (cum[i + 1] - cum[i]) * u;
                rope.push((arc, id, closure == Closure::Under, sign));
                chord.push((t, id, sign));
            }
        }
    }
    rope.sort_by(|a, b| a.0.total_cmp(&b.0));
    chord.sort_by(|a, b| a.0.total_cmp(&b.0));
    let added = chord.len();
    let mut passages: Vec<(usize, bool, i8)> =
        rope.iter().map(|&(_, id, over, s)| (id, over, s)).collect();
    passages.extend(
        chord
            .iter()
            .map(|&(_, id, s)| (id, closure == Closure::Over, s)),
    );
    Ok((Diagram::from_gauss(&passages)?, added))
}
