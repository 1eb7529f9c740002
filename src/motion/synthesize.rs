//! Synthesis, the inverse of binding (paper §5): the editor's user points at absolute places on
//! the image; we turn them into parametric commands bound to the rope's structure, so the
//! demonstration generalises to the rope however it lies next time.

use super::bind::{Held, RopePoint, locate};
use crate::geometry::{P2, heading, top, wrap_angle};
use crate::knot::KnotGraph;
use crate::lang::parametric::{Command, Direction, SegmentPosition};

/// Why a command could not be synthesized from the points given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SynthError {
    #[error("the knot graph has no rope to point at; run `create` first")]
    NoRope,
    #[error("the orientation point is on the destination; click a second point away from it")]
    NoOrientation,
    #[error("nothing is held: make a grasp before a move")]
    NothingHeld,
}

/// The segment position at arc length `s` along the rope.
fn position_at(graph: &KnotGraph, s: f64) -> SegmentPosition {
    let idx = graph
        .segments
        .iter()
        .rposition(|seg| seg.start_arc_length <= s)
        .unwrap_or(0);
    let seg = &graph.segments[idx];
    let len = seg.length();
    let proportion = if len > 0.0 {
        ((s - seg.start_arc_length) / len).clamp(0.0, 1.0)
    } else {
        0.0
    };
    SegmentPosition {
        segment: idx,
        proportion,
    }
}

/// The nearest centreline point to `q` in the top-down view, skipping arc lengths in `skip`.
fn nearest_arc_length(graph: &KnotGraph, q: &P2, skip: Option<(f64, f64)>) -> Option<f64> {
    let pts = graph.centerline.points();
    let cum = graph.centerline.cumulative();
    let mut best: Option<(f64, f64)> = None; // (distance, s)
    for i in 0..pts.len().saturating_sub(1) {
        let a = top(&pts[i]);
        let ab = top(&pts[i + 1]) - a;
        let len2 = ab.norm_squared();
        let f = if len2 > 0.0 {
            ((q - a).dot(&ab) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let s = cum[i] + (cum[i + 1] - cum[i]) * f;
        if let Some((lo, hi)) = skip
            && s > lo
            && s < hi
        {
            continue;
        }
        let d = (a + ab * f - q).norm();
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, s));
        }
    }
    best.map(|(_, s)| s)
}

/// A `grasp` at the contour point nearest the click; also returns that point (the editor's
/// open square) and its distance from the click.
pub fn synthesize_grasp(
    graph: &KnotGraph,
    click: &P2,
) -> Result<(Command, RopePoint, f64), SynthError> {
    let s = nearest_arc_length(graph, click, None).ok_or(SynthError::NoRope)?;
    let pos = position_at(graph, s);
    let r = locate(graph, pos, "grasp").map_err(|_| SynthError::NoRope)?;
    let d = (top(&r.point) - click).norm();
    Ok((Command::Grasp(pos), r, d))
}

/// A `move` that takes the held point to `destination`, with the rope there pointing toward
/// `orientation_point`, through a via point given by `mid_point`'s offset from the straight
/// path, turning in `direction`. The reference point is the rope point nearest the destination,
/// away from the held stretch (within a quarter of the rope's length of the held point), since
/// that stretch moves with the hand. Returns the command and the reference point (the editor's
/// open square).
pub fn synthesize_move(
    graph: &KnotGraph,
    held: &Held,
    destination: &P2,
    orientation_point: &P2,
    mid_point: &P2,
    direction: Direction,
) -> Result<(Command, RopePoint), SynthError> {
    let dir = orientation_point - destination;
    if dir.norm() < 1e-9 {
        return Err(SynthError::NoOrientation);
    }
    let quarter = 0.25 * graph.centerline.length();
    let skip = held.arc_length.map(|s| (s - quarter, s + quarter));
    let s = nearest_arc_length(graph, destination, skip)
        .or_else(|| nearest_arc_length(graph, destination, None))
        .ok_or(SynthError::NoRope)?;
    let reference = locate(graph, position_at(graph, s), "move").map_err(|_| SynthError::NoRope)?;
    let p_r = top(&reference.point);
    let offset = destination - p_r;
    let distance = offset.norm() / reference.segment_length;
    let theta = if offset.norm() > 1e-15 {
        wrap_angle(heading(&offset) - reference.orientation)
    } else {
        0.0
    };
    let phi = wrap_angle(heading(&dir) - reference.orientation);
    let chord = destination - held.point;
    let excursion = if chord.norm_squared() > 1e-18 {
        let mid = held.point + chord * 0.5;
        let left = crate::geometry::V2::new(-chord.y, chord.x);
        (mid_point - mid).dot(&left) / chord.norm_squared()
    } else {
        0.0
    };
    Ok((
        Command::Move {
            reference: reference.position,
            distance,
            theta_deg: theta.to_degrees(),
            phi_deg: phi.to_degrees(),
            excursion,
            direction,
        },
        reference,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::P3;
    use crate::motion::{Bound, bind, via_point_for_test};
    use proptest::prelude::*;

    /// A smooth random rope: a sum of a few sinusoids, heights bumped so crossings are decided.
    fn rope(coeffs: &[f64; 6]) -> Option<KnotGraph> {
        let pts: Vec<P3> = (0..400)
            .map(|i| {
                let t = i as f64 / 399.0;
                let a = std::f64::consts::TAU * t;
                P3::new(
                    -0.4 + 0.8 * t + coeffs[0] * (2.0 * a).sin() + coeffs[1] * (3.0 * a).cos(),
                    coeffs[2] * a.sin() + coeffs[3] * (2.0 * a).cos() + coeffs[4] * (5.0 * a).sin(),
                    0.005 + 0.003 * (1.0 + (7.0 * a + coeffs[5]).sin()),
                )
            })
            .collect();
        KnotGraph::from_centerline(&pts).ok()
    }

    #[test]
    fn grasp_picks_the_nearest_contour_point() {
        let g =
            KnotGraph::from_centerline(&[P3::new(-0.5, 0.0, 0.0), P3::new(0.5, 0.0, 0.0)]).unwrap();
        let (c, r, d) = synthesize_grasp(&g, &P2::new(0.3, 0.04)).unwrap();
        assert_eq!(
            c,
            Command::Grasp(SegmentPosition {
                segment: 0,
                proportion: 0.8
            })
        );
        assert!((top(&r.point) - P2::new(0.3, 0.0)).norm() < 1e-12);
        assert!((d - 0.04).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn binding_a_synthesized_move_reproduces_the_points(
            coeffs in proptest::array::uniform6(-0.15f64..0.15),
            grasp_at in 0.0f64..1.0,
            dest in (-0.4f64..0.4, -0.3f64..0.3),
            orient in 0.0f64..std::f64::consts::TAU,
            mid in (-0.4f64..0.4, -0.3f64..0.3),
            dir in prop_oneof![Just(Direction::Clockwise), Just(Direction::Counterclockwise), Just(Direction::MinAngle)],
        ) {
            let Some(g) = rope(&coeffs) else { return Ok(()); };
            let click = top(&g.centerline.at_proportion(grasp_at).point);
            let (grasp, _, _) = synthesize_grasp(&g, &click).unwrap();
            let Bound::Grasp(r) = bind(&grasp, &g, None).unwrap() else { unreachable!() };
            prop_assert!((top(&r.point) - click).norm() < 1e-9);
            let held = Bound::Grasp(r).held_after(None).unwrap();
            let d = P2::new(dest.0, dest.1);
            let o = d + crate::geometry::unit(orient) * 0.05;
            let m = P2::new(mid.0, mid.1);
            let (mv, _) = synthesize_move(&g, &held, &d, &o, &m, dir).unwrap();
            let Bound::Move(b) = bind(&mv, &g, Some(&held)).unwrap() else { unreachable!() };
            prop_assert!((b.destination - d).norm() < 1e-9, "{:?} vs {:?}", b.destination, d);
            prop_assert!(wrap_angle(b.goal_orientation - orient).abs() < 1e-9);
            // The via point is the click's projection on the perpendicular bisector of P0P1.
            let expect = via_point_for_test(&held.point, &d, &m);
            prop_assert!((b.via - expect).norm() < 1e-9);
        }
    }
}
