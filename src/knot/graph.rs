//! Building the knot graph from a rope centreline.
//!
//! The centreline is an ordered 3-D polyline from the standing end to the free end. Its
//! top-down projection is intersected with itself through a uniform grid (each piece is tested
//! only against pieces sharing a grid cell, so 10 000 points cost milliseconds, not an O(n²)
//! scan). To be robust for touching, collinear and exactly-overlapping pieces, the projection is
//! first put in general position by a tiny deterministic perturbation (10⁻⁹ of the rope's
//! extent): a genuine crossing survives it, a degenerate contact becomes either nothing or a
//! Reidemeister-II pair, never a half-counted crossing. Piece parameters are half-open so a
//! crossing through a shared vertex is counted once.

use crate::geometry::{P2, P3, Polyline, V2, cross2, segment_intersection, top};
use serde::Serialize;
use std::fmt;

/// One end of a segment: a rope end or a crossing (by id, 1-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Vertex {
    StandingEnd,
    FreeEnd,
    Crossing(usize),
}

/// An uncrossed stretch of rope: an edge of the knot graph.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// 0 at the standing end.
    pub index: usize,
    /// Contour in the table frame (m).
    pub contour: Polyline,
    /// Arc length of the segment's start along the whole rope.
    pub start_arc_length: f64,
    pub start: Vertex,
    pub end: Vertex,
    /// The contour in image pixels, when the graph came from (or was projected to) an image.
    pub pixels: Option<Vec<P2>>,
}

impl Segment {
    pub fn length(&self) -> f64 {
        self.contour.length()
    }
}

/// A passage of the rope through a crossing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Passage {
    /// Crossing id (1-based, in the order first met from the standing end).
    pub crossing: usize,
    /// Whether the rope passes over here.
    pub over: bool,
    /// Arc length along the rope.
    pub arc_length: f64,
    /// Crossing sign (+1 right-handed, −1 left-handed).
    pub sign: i8,
}

/// A self-crossing of the rope's projection.
#[derive(Clone, Debug, PartialEq)]
pub struct Crossing {
    /// 1-based, numbered in the order first met from the standing end.
    pub id: usize,
    /// Where, in the table plane (m).
    pub at: P2,
    /// The segments that meet at the over strand: `[i, i + 1]`.
    pub over: [usize; 2],
    /// The segments that meet at the under strand: `[j, j + 1]`.
    pub under: [usize; 2],
    /// +1 for a right-handed crossing, −1 for a left-handed one (rope oriented standing end →
    /// free end): +1 when the under strand runs counterclockwise of the over strand.
    pub sign: i8,
    /// Arc lengths of the over and under passages.
    pub over_arc_length: f64,
    pub under_arc_length: f64,
}

/// A crossing as found in the projection, before deciding which strand is over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawCrossing {
    /// Where, in the table plane.
    pub at: P2,
    /// Arc lengths of the two passages, `first < second`.
    pub first_arc_length: f64,
    pub second_arc_length: f64,
    /// Heights of the centreline at each passage.
    pub first_z: f64,
    pub second_z: f64,
    /// Top-down tangents of each strand there (toward the free end).
    pub first_direction: V2,
    pub second_direction: V2,
}

/// How to tell which strand is over at a crossing: `Ok(true)` when the first passage (nearer
/// the standing end) is the over strand.
pub type OverRule<'a> = dyn Fn(&RawCrossing) -> Result<bool, GraphError> + 'a;

/// Why a centreline could not become a knot graph.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GraphError {
    #[error("the rope has {0} distinct point(s); a centreline needs at least 2")]
    TooFewPoints(usize),
    #[error("point {index} is not finite ({x}, {y}, {z}); every coordinate must be a number")]
    NotFinite {
        index: usize,
        x: f64,
        y: f64,
        z: f64,
    },
    #[error(
        "the strands crossing at ({x:.4}, {y:.4}) m lie at the same height ({z:.4} m), so \
         neither is over; give the over strand a higher z there"
    )]
    UndecidedCrossing { x: f64, y: f64, z: f64 },
    #[error("{0}")]
    Other(String),
}

/// The knot graph of paper §4: segments (edges) in order from the standing end, crossings and
/// ends (vertices), with the centreline they were built from.
#[derive(Clone, Debug, PartialEq)]
pub struct KnotGraph {
    pub centerline: Polyline,
    pub segments: Vec<Segment>,
    pub crossings: Vec<Crossing>,
    /// Every passage through a crossing, in order along the rope (2 per crossing).
    pub passages: Vec<Passage>,
}

impl KnotGraph {
    /// Builds the graph from a 3-D centreline, deciding over/under by height (the strand with
    /// the higher z at the crossing is over).
    pub fn from_centerline(points: &[P3]) -> Result<KnotGraph, GraphError> {
        Self::from_centerline_with(points, &over_by_height)
    }

    /// Builds the graph, asking `rule` which strand is over at each crossing (vision decides
    /// from depth or shading; the simulator from heights).
    pub fn from_centerline_with(
        points: &[P3],
        rule: &OverRule<'_>,
    ) -> Result<KnotGraph, GraphError> {
        for (index, p) in points.iter().enumerate() {
            if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
                return Err(GraphError::NotFinite {
                    index,
                    x: p.x,
                    y: p.y,
                    z: p.z,
                });
            }
        }
        let centerline = Polyline::new(points.iter().copied());
        if centerline.len() < 2 {
            return Err(GraphError::TooFewPoints(centerline.len()));
        }
        let raw = find_crossings(&centerline);
        let mut decided = Vec::with_capacity(raw.len());
        for r in raw {
            let first_over = rule(&r)?;
            decided.push((r, first_over));
        }
        // Crossing ids in order first met: raw crossings sorted by their first passage.
        decided.sort_by(|a, b| a.0.first_arc_length.total_cmp(&b.0.first_arc_length));
        let mut passages = Vec::with_capacity(decided.len() * 2);
        let mut signs = Vec::with_capacity(decided.len());
        for (k, (r, first_over)) in decided.iter().enumerate() {
            let (o, u) = if *first_over {
                (r.first_direction, r.second_direction)
            } else {
                (r.second_direction, r.first_direction)
            };
            let sign: i8 = if cross2(&o, &u) > 0.0 { 1 } else { -1 };
            signs.push(sign);
            let id = k + 1;
            passages.push(Passage {
                crossing: id,
                over: *first_over,
                arc_length: r.first_arc_length,
                sign,
            });
            passages.push(Passage {
                crossing: id,
                over: !*first_over,
                arc_length: r.second_arc_length,
                sign,
            });
        }
        passages.sort_by(|a, b| a.arc_length.total_cmp(&b.arc_length));

        // Segments: split the centreline at every passage.
        let mut segments = Vec::with_capacity(passages.len() + 1);
        let mut start_s = 0.0;
        let mut start_v = Vertex::StandingEnd;
        for (i, p) in passages.iter().enumerate() {
            segments.push(Segment {
                index: i,
                contour: centerline.slice(start_s, p.arc_length),
                start_arc_length: start_s,
                start: start_v,
                end: Vertex::Crossing(p.crossing),
                pixels: None,
            });
            start_s = p.arc_length;
            start_v = Vertex::Crossing(p.crossing);
        }
        segments.push(Segment {
            index: passages.len(),
            contour: centerline.slice(start_s, centerline.length()),
            start_arc_length: start_s,
            start: start_v,
            end: Vertex::FreeEnd,
            pixels: None,
        });

        let crossings = decided
            .iter()
            .enumerate()
            .map(|(k, (r, first_over))| {
                let id = k + 1;
                let at = |over: bool| {
                    let i = passages
                        .iter()
                        .position(|p| p.crossing == id && p.over == over)
                        .unwrap_or(0);
                    [i, i + 1]
                };
                let (over_s, under_s) = if *first_over {
                    (r.first_arc_length, r.second_arc_length)
                } else {
                    (r.second_arc_length, r.first_arc_length)
                };
                Crossing {
                    id,
                    at: r.at,
                    over: at(true),
                    under: at(false),
                    sign: signs[k],
                    over_arc_length: over_s,
                    under_arc_length: under_s,
                }
            })
            .collect();
        Ok(KnotGraph {
            centerline,
            segments,
            crossings,
            passages,
        })
    }

    /// Number of segments (2k + 1 for k crossings).
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// The signed Gauss code, e.g. `O1+ U2+ O3+ U1+ O2+ U3+`; empty with no crossings.
    pub fn gauss_code(&self) -> String {
        self.passages
            .iter()
            .map(|p| {
                format!(
                    "{}{}{}",
                    if p.over { 'O' } else { 'U' },
                    p.crossing,
                    if p.sign > 0 { '+' } else { '-' }
                )
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// The standing end (start of the centreline).
    pub fn standing_end(&self) -> P3 {
        self.centerline.points()[0]
    }

    /// The free end (end of the centreline).
    pub fn free_end(&self) -> P3 {
        *self.centerline.points().last().unwrap_or(&P3::origin())
    }

    /// Fills every segment's pixel contour by projecting it through `project`.
    pub fn attach_pixels(&mut self, project: impl Fn(&P3) -> Option<P2>) {
        for s in &mut self.segments {
            s.pixels = Some(s.contour.points().iter().filter_map(&project).collect());
        }
    }

    /// The graph as the JSON document of `knotwork graph --json` (docs/formats.md).
    pub fn to_json(&self) -> serde_json::Value {
        let r = |x: f64| (x * 1e6).round() / 1e6;
        serde_json::json!({
            "segments": self.segments.iter().map(|s| {
                let mut v = serde_json::json!({
                    "index": s.index,
                    "length": r(s.length()),
                    "points": s.contour.points().iter().map(|p| [r(p.x), r(p.y), r(p.z)]).collect::<Vec<_>>(),
                });
                if let Some(px) = &s.pixels {
                    v["pixels"] = serde_json::json!(px.iter().map(|p| [r(p.x), r(p.y)]).collect::<Vec<_>>());
                }
                v
            }).collect::<Vec<_>>(),
            "crossings": self.crossings.iter().map(|c| serde_json::json!({
                "id": c.id,
                "at": [r(c.at.x), r(c.at.y)],
                "over": c.over,
                "under": c.under,
                "sign": c.sign,
            })).collect::<Vec<_>>(),
            "gauss_code": self.gauss_code(),
        })
    }
}

impl fmt::Display for KnotGraph {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "segments: {}", self.segments.len())?;
        writeln!(f, "crossings: {}", self.crossings.len())?;
        for c in &self.crossings {
            writeln!(
                f,
                "  {}: at ({:.3}, {:.3}) over {}-{} under {}-{} sign {:+}",
                c.id, c.at.x, c.at.y, c.over[0], c.over[1], c.under[0], c.under[1], c.sign
            )?;
        }
        write!(f, "gauss code: {}", self.gauss_code())
    }
}

/// The default rule: the higher strand is over.
fn over_by_height(r: &RawCrossing) -> Result<bool, GraphError> {
    let dz = r.first_z - r.second_z;
    if dz.abs() < 1e-9 {
        return Err(GraphError::UndecidedCrossing {
            x: r.at.x,
            y: r.at.y,
            z: r.first_z,
        });
    }
    Ok(dz > 0.0)
}

/// Deterministic tiny offsets that put the projection in general position.
fn perturbation(i: usize, scale: f64) -> V2 {
    // A fixed-seed integer hash per point; no state, so the same input gives the same graph.
    let h = |k: u64| {
        let mut x = k.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
        x ^= x >> 31;
        x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x ^= x >> 27;
        (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    V2::new(h(2 * i as u64), h(2 * i as u64 + 1)) * scale
}

/// All transversal self-crossings of the top-down projection.
fn find_crossings(line: &Polyline) -> Vec<RawCrossing> {
    let pts = line.points();
    let n = pts.len();
    if n < 4 {
        return Vec::new();
    }
    let (mut lo, mut hi) = (top(&pts[0]), top(&pts[0]));
    for p in pts {
        lo = lo.inf(&top(p));
        hi = hi.sup(&top(p));
    }
    let extent = (hi - lo).norm().max(1e-9);
    let flat: Vec<P2> = pts
        .iter()
        .enumerate()
        .map(|(i, p)| top(p) + perturbation(i, extent * 1e-9))
        .collect();
    // Grid cell: about twice the mean piece length, at most ~4n cells per side.
    let mean_piece = line.length() / (n - 1) as f64;
    let cell = (2.0 * mean_piece).max(extent / 4096.0).max(1e-12);
    // Grid keys from the lower corner, so cells do not depend on where the rope lies.
    let shifted: Vec<P2> = flat.iter().map(|p| P2::from(p - lo)).collect();
    let last_piece = n - 2;
    let mut found: Vec<(usize, usize, f64, f64)> = Vec::new();
    for (i, j) in crate::geometry::nearby_piece_pairs(&shifted, cell) {
        if let Some((s, t)) = segment_intersection(&flat[i], &flat[i + 1], &flat[j], &flat[j + 1]) {
            // Half-open pieces: a crossing at a shared vertex belongs to the later piece.
            let s_ok = s < 1.0 || i == last_piece;
            let t_ok = t < 1.0 || j == last_piece;
            if s_ok && t_ok {
                found.push((i, j, s, t));
            }
        }
    }
    let cum = line.cumulative();
    found
        .into_iter()
        .map(|(i, j, s, t)| {
            let along = |k: usize, f: f64| cum[k] + (cum[k + 1] - cum[k]) * f;
            let z = |k: usize, f: f64| pts[k].z + (pts[k + 1].z - pts[k].z) * f;
            let dir = |k: usize| {
                let d = flat[k + 1] - flat[k];
                d / d.norm().max(1e-300)
            };
            let at = top(&pts[i]) + (top(&pts[i + 1]) - top(&pts[i])) * s;
            RawCrossing {
                at,
                first_arc_length: along(i, s),
                second_arc_length: along(j, t),
                first_z: z(i, s),
                second_z: z(j, t),
                first_direction: dir(i),
                second_direction: dir(j),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A planar loop: the rope runs along +x, loops counterclockwise and crosses itself.
    fn loop_rope(first_over: bool) -> Vec<P3> {
        let mut pts = vec![P3::new(-0.5, 0.0, 0.0)];
        let zc = |over| if over { 0.01 } else { 0.0 };
        // Along +x to (0.1, 0), passing (0, 0) at height zc(first_over).
        pts.push(P3::new(0.0, 0.0, zc(first_over)));
        pts.push(P3::new(0.1, 0.0, 0.0));
        // Up and back across x = 0 going down (−y).
        pts.push(P3::new(0.1, 0.1, 0.0));
        pts.push(P3::new(0.0, 0.1, 0.0));
        pts.push(P3::new(0.0, 0.0, zc(!first_over)));
        pts.push(P3::new(0.0, -0.2, 0.0));
        pts
    }

    #[test]
    fn straight_rope_has_one_segment_and_no_code() {
        let g =
            KnotGraph::from_centerline(&[P3::new(-0.5, 0.0, 0.0), P3::new(0.5, 0.0, 0.0)]).unwrap();
        assert_eq!(g.segment_count(), 1);
        assert_eq!(g.gauss_code(), "");
        assert!((g.segments[0].length() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn one_loop_gives_three_segments_and_a_signed_code() {
        let g = KnotGraph::from_centerline(&loop_rope(true)).unwrap();
        assert_eq!(g.segment_count(), 3);
        assert_eq!(g.crossings.len(), 1);
        let c = &g.crossings[0];
        assert_eq!(c.over, [0, 1]);
        assert_eq!(c.under, [1, 2]);
        // Over strand runs +x, under runs −y: under is clockwise of over → left-handed.
        assert_eq!(c.sign, -1);
        assert_eq!(g.gauss_code(), "O1- U1-");
        assert!((c.at.x).abs() < 1e-6 && (c.at.y).abs() < 1e-6);
        let g2 = KnotGraph::from_centerline(&loop_rope(false)).unwrap();
        assert_eq!(g2.gauss_code(), "U1+ O1+");
        let total: f64 = g.segments.iter().map(|s| s.length()).sum();
        assert!((total - g.centerline.length()).abs() < 1e-9);
    }

    #[test]
    fn same_height_crossing_is_a_clear_error() {
        let mut pts = loop_rope(true);
        for p in &mut pts {
            p.z = 0.0;
        }
        let err = KnotGraph::from_centerline(&pts).unwrap_err();
        assert!(matches!(err, GraphError::UndecidedCrossing { .. }), "{err}");
    }

    #[test]
    fn bad_inputs_are_errors_not_panics() {
        assert!(KnotGraph::from_centerline(&[]).is_err());
        assert!(KnotGraph::from_centerline(&[P3::origin()]).is_err());
        assert!(KnotGraph::from_centerline(&[P3::origin(), P3::origin()]).is_err());
        assert!(KnotGraph::from_centerline(&[P3::origin(), P3::new(f64::NAN, 0.0, 0.0)]).is_err());
    }

    #[test]
    fn crossing_through_a_shared_vertex_counts_once() {
        // The second strand passes exactly through a vertex of the first.
        let pts = vec![
            P3::new(-1.0, 0.0, 0.0),
            P3::new(0.0, 0.0, 0.01),
            P3::new(1.0, 0.0, 0.0),
            P3::new(1.0, 1.0, 0.0),
            P3::new(0.0, 1.0, 0.0),
            P3::new(0.0, 0.0, 0.0),
            P3::new(0.0, -1.0, 0.0),
        ];
        let g = KnotGraph::from_centerline(&pts).unwrap();
        assert_eq!(g.crossings.len(), 1, "{}", g.gauss_code());
    }

    #[test]
    fn ten_thousand_point_helix_counts_its_crossings() {
        // A flattened helix drawn along x: each turn crosses the previous turn's path twice?
        // Use a trochoid: x = a t − b sin t, y = b cos t, with b > a gives one loop per turn.
        let turns = 20.0;
        let n = 10_000;
        let pts: Vec<P3> = (0..n)
            .map(|i| {
                let t = i as f64 / (n - 1) as f64 * turns * std::f64::consts::TAU;
                P3::new(
                    0.01 * t - 0.03 * t.sin(),
                    0.03 * t.cos(),
                    0.01 + 0.005 * t.sin(),
                )
            })
            .collect();
        let g = KnotGraph::from_centerline(&pts).unwrap();
        // One self-crossing per full loop of the trochoid (the first loop is open at t = 0).
        assert!(
            (turns as usize - 1..=turns as usize).contains(&g.crossings.len()),
            "{} crossings",
            g.crossings.len()
        );
        assert_eq!(g.segment_count(), 2 * g.crossings.len() + 1);
    }
}
