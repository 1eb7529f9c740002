//! An ordered 3-D polyline with cumulative arc length: the rope centreline and every
//! segment's contour. Arc length is measured in the top-down projection plus height, i.e.
//! true 3-D length, so a proportion along a segment is a fraction of rope, not of image.

use super::{P2, P3, V2, top};
use serde::{Deserialize, Serialize};

/// A polyline with its cumulative arc lengths (`cumulative[0] == 0`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Polyline {
    points: Vec<P3>,
    cumulative: Vec<f64>,
}

/// A point found on a polyline: where it is, the piece it lies on and its arc length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolylinePoint {
    pub point: P3,
    /// Index `i` of the piece `points[i]..points[i+1]` the point lies on.
    pub piece: usize,
    /// Arc length from the polyline's start.
    pub arc_length: f64,
}

impl Polyline {
    /// Builds a polyline; points that repeat their predecessor are dropped so every piece
    /// has a direction.
    pub fn new(points: impl IntoIterator<Item = P3>) -> Self {
        let mut kept: Vec<P3> = Vec::new();
        for p in points {
            if kept.last().is_none_or(|q| (p - q).norm() > 1e-12) {
                kept.push(p);
            }
        }
        let mut cumulative = Vec::with_capacity(kept.len());
        let mut total = 0.0;
        for (i, p) in kept.iter().enumerate() {
            if i > 0 {
                total += (p - kept[i - 1]).norm();
            }
            cumulative.push(total);
        }
        Polyline {
            points: kept,
            cumulative,
        }
    }

    pub fn points(&self) -> &[P3] {
        &self.points
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Cumulative arc length at each point.
    pub fn cumulative(&self) -> &[f64] {
        &self.cumulative
    }

    /// Total length (m).
    pub fn length(&self) -> f64 {
        self.cumulative.last().copied().unwrap_or(0.0)
    }

    /// The point at arc length `s`, clamped to the polyline.
    pub fn at_arc_length(&self, s: f64) -> PolylinePoint {
        let n = self.points.len();
        if n == 0 {
            return PolylinePoint {
                point: P3::origin(),
                piece: 0,
                arc_length: 0.0,
            };
        }
        if n == 1 || s <= 0.0 {
            return PolylinePoint {
                point: self.points[0],
                piece: 0,
                arc_length: 0.0,
            };
        }
        let total = self.length();
        if s >= total {
            return PolylinePoint {
                point: self.points[n - 1],
                piece: n - 2,
                arc_length: total,
            };
        }
        let piece = match self.cumulative.binary_search_by(|c| c.total_cmp(&s)) {
            Ok(i) => i.min(n - 2),
            Err(i) => i - 1,
        };
        let a = self.points[piece];
        let b = self.points[piece + 1];
        let span = self.cumulative[piece + 1] - self.cumulative[piece];
        let f = if span > 0.0 {
            (s - self.cumulative[piece]) / span
        } else {
            0.0
        };
        PolylinePoint {
            point: a + (b - a) * f,
            piece,
            arc_length: s,
        }
    }

    /// The point at fraction `p` ∈ [0, 1] of the length.
    pub fn at_proportion(&self, p: f64) -> PolylinePoint {
        self.at_arc_length(p.clamp(0.0, 1.0) * self.length())
    }

    /// The top-down unit tangent (toward the polyline's end) at arc length `s`, averaged over
    /// a window of `window` metres either side so that pixel noise in traced contours does not
    /// swing it. Falls back to the nearest piece when the window is degenerate.
    pub fn tangent_at(&self, s: f64, window: f64) -> V2 {
        let n = self.points.len();
        if n < 2 {
            return V2::new(1.0, 0.0);
        }
        let a = top(&self.at_arc_length(s - window).point);
        let b = top(&self.at_arc_length(s + window).point);
        let d = b - a;
        if d.norm() > 1e-12 {
            return d.normalize();
        }
        let piece = self.at_arc_length(s).piece;
        let d = top(&self.points[piece + 1]) - top(&self.points[piece]);
        if d.norm() > 1e-12 {
            d.normalize()
        } else {
            V2::new(1.0, 0.0)
        }
    }

    /// The nearest point to `q` in the top-down projection.
    pub fn nearest_top(&self, q: &P2) -> Option<(PolylinePoint, f64)> {
        let n = self.points.len();
        if n == 0 {
            return None;
        }
        if n == 1 {
            let d = (top(&self.points[0]) - q).norm();
            return Some((
                PolylinePoint {
                    point: self.points[0],
                    piece: 0,
                    arc_length: 0.0,
                },
                d,
            ));
        }
        let mut best: Option<(PolylinePoint, f64)> = None;
        for i in 0..n - 1 {
            let a3 = self.points[i];
            let b3 = self.points[i + 1];
            let a = top(&a3);
            let ab = top(&b3) - a;
            let len2 = ab.norm_squared();
            let f = if len2 > 0.0 {
                ((q - a).dot(&ab) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let p = a + ab * f;
            let d = (p - q).norm();
            if best.as_ref().is_none_or(|(_, bd)| d < *bd) {
                let span = self.cumulative[i + 1] - self.cumulative[i];
                best = Some((
                    PolylinePoint {
                        point: a3 + (b3 - a3) * f,
                        piece: i,
                        arc_length: self.cumulative[i] + span * f,
                    },
                    d,
                ));
            }
        }
        best
    }

    /// The sub-polyline between arc lengths `s0 < s1`, with interpolated end points.
    pub fn slice(&self, s0: f64, s1: f64) -> Polyline {
        let a = self.at_arc_length(s0);
        let b = self.at_arc_length(s1);
        let mut pts = vec![a.point];
        for i in (a.piece + 1)..=b.piece {
            if self.cumulative[i] > a.arc_length && self.cumulative[i] < b.arc_length {
                pts.push(self.points[i]);
            }
        }
        pts.push(b.point);
        Polyline::new(pts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight() -> Polyline {
        Polyline::new((0..=10).map(|i| P3::new(-0.5 + i as f64 * 0.1, 0.0, 0.0)))
    }

    #[test]
    fn arc_length_and_proportion() {
        let p = straight();
        assert!((p.length() - 1.0).abs() < 1e-12);
        let q = p.at_proportion(0.25).point;
        assert!((q.x + 0.25).abs() < 1e-12 && q.y.abs() < 1e-12);
    }

    #[test]
    fn nearest_point_projects_onto_the_line() {
        let (hit, d) = straight().nearest_top(&P2::new(0.13, 0.2)).unwrap();
        assert!((hit.point.x - 0.13).abs() < 1e-12);
        assert!((d - 0.2).abs() < 1e-12);
        assert!((hit.arc_length - 0.63).abs() < 1e-12);
    }

    #[test]
    fn slice_keeps_interior_points() {
        let s = straight().slice(0.05, 0.55);
        assert!((s.length() - 0.5).abs() < 1e-12);
        assert_eq!(s.len(), 7);
    }
}
