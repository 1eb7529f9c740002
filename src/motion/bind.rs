//! Binding (paper §4.1): a parametric command means nothing until it meets a rope. `bind`
//! maps it onto the knot graph made by the latest `create`, giving table-frame geometry:
//! the grasp point and the rope's orientation there; for a move, the reference point p_r, the
//! destination P1, the via point Pm (the excursion rule of §4.1.2), the goal orientation φ1 and
//! the signed rotation from the held rope's orientation φ0.

use crate::geometry::{P2, P3, V2, heading, top, unit, wrap_angle};
use crate::knot::KnotGraph;
use crate::lang::parametric::{Command, Direction, Program, SegmentPosition};
use std::f64::consts::{PI, TAU};

/// Half-width of the arc-length window over which the rope's orientation is averaged (m).
/// One centimetre smooths a traced contour's pixel steps yet follows a knot's tight bends.
pub const ORIENTATION_WINDOW_M: f64 = 0.01;

/// A located point on the rope.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RopePoint {
    pub position: SegmentPosition,
    /// Table-frame point on the centreline.
    pub point: P3,
    /// Rope orientation there: heading of the tangent toward the free end (rad).
    pub orientation: f64,
    /// Arc length along the whole rope (m).
    pub arc_length: f64,
    /// Length of the segment it lies on (m): the unit of `move` distances.
    pub segment_length: f64,
}

/// The held rope point: where the gripper holds it and the rope's orientation there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Held {
    pub point: P2,
    pub orientation: f64,
    /// Arc length of the held point along the rope when grasped, if known.
    pub arc_length: Option<f64>,
}

/// The geometry of a bound `move`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundMove {
    pub reference: RopePoint,
    /// P0 and φ0: where the held point starts and its orientation.
    pub start: P2,
    pub start_orientation: f64,
    /// P1 and φ1.
    pub destination: P2,
    pub goal_orientation: f64,
    /// Pm: the via point.
    pub via: P2,
    /// Signed rotation φ1 − φ0 in the chosen sense (rad; + is counterclockwise).
    pub rotation: f64,
    pub direction: Direction,
}

/// A command bound to a rope.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    Grasp(RopePoint),
    Move(BoundMove),
    /// Release at the held point (if anything was held).
    Drop(Option<P2>),
    Create,
}

impl Bound {
    /// The held state after this command, given the state before it.
    pub fn held_after(&self, before: Option<Held>) -> Option<Held> {
        match self {
            Bound::Grasp(r) => Some(Held {
                point: top(&r.point),
                orientation: r.orientation,
                arc_length: Some(r.arc_length),
            }),
            Bound::Move(m) => Some(Held {
                point: m.destination,
                orientation: m.goal_orientation,
                arc_length: before.and_then(|h| h.arc_length),
            }),
            Bound::Drop(_) => None,
            Bound::Create => before,
        }
    }

    /// JSON for `knotwork bind --json` (docs/formats.md).
    pub fn to_json(&self, line: usize) -> serde_json::Value {
        let r = |x: f64| (x * 1e6).round() / 1e6;
        let deg = |a: f64| (a.to_degrees() * 1e4).round() / 1e4;
        let p = |q: &P2| [r(q.x), r(q.y)];
        match self {
            Bound::Grasp(g) => serde_json::json!({
                "line": line, "kind": "grasp",
                "point": p(&top(&g.point)),
                "orientation_deg": deg(g.orientation),
                "segment": g.position.segment,
            }),
            Bound::Move(m) => serde_json::json!({
                "line": line, "kind": "move",
                "reference": p(&top(&m.reference.point)),
                "start": p(&m.start),
                "destination": p(&m.destination),
                "via": p(&m.via),
                "start_orientation_deg": deg(m.start_orientation),
                "orientation_deg": deg(m.goal_orientation),
                "rotation_deg": deg(m.rotation),
            }),
            Bound::Drop(at) => serde_json::json!({
                "line": line, "kind": "drop", "point": at.map(|q| p(&q)),
            }),
            Bound::Create => serde_json::json!({"line": line, "kind": "create"}),
        }
    }
}

/// Why a command could not be bound.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BindError {
    #[error(
        "`{command}` refers to segment {segment}, but the rope has {count} segment{} (0 to {}); \
         the knot graph changed or the program expects another crossing",
        if *count == 1 { "" } else { "s" }, count.saturating_sub(1)
    )]
    NoSuchSegment {
        command: &'static str,
        segment: usize,
        count: usize,
    },
    #[error("`move` with nothing held: grasp the rope first")]
    NothingHeld,
    #[error("`grasp` while already holding the rope: drop it first")]
    AlreadyHolding,
    #[error("segment {segment} has zero length; the knot graph is degenerate there")]
    EmptySegment { segment: usize },
}

/// Locates a segment position on the graph (paper §4.1.1).
pub fn locate(
    graph: &KnotGraph,
    pos: SegmentPosition,
    command: &'static str,
) -> Result<RopePoint, BindError> {
    let count = graph.segments.len();
    let seg = graph
        .segments
        .get(pos.segment)
        .ok_or(BindError::NoSuchSegment {
            command,
            segment: pos.segment,
            count,
        })?;
    let length = seg.length();
    if length <= 0.0 {
        return Err(BindError::EmptySegment {
            segment: pos.segment,
        });
    }
    let s = seg.start_arc_length + pos.proportion.clamp(0.0, 1.0) * length;
    let point = graph.centerline.at_arc_length(s).point;
    let t = graph.centerline.tangent_at(
        s,
        ORIENTATION_WINDOW_M.min(0.25 * graph.centerline.length()),
    );
    Ok(RopePoint {
        position: pos,
        point,
        orientation: heading(&t),
        arc_length: s,
        segment_length: length,
    })
}

/// The signed rotation from φ0 to φ1 in the given sense: counterclockwise in [0, 2π),
/// clockwise in (−2π, 0], min-angle in (−π, π].
pub fn rotation_for(phi0: f64, phi1: f64, direction: Direction) -> f64 {
    let d = phi1 - phi0;
    match direction {
        Direction::Counterclockwise => d.rem_euclid(TAU) % TAU,
        Direction::Clockwise => -((-d).rem_euclid(TAU) % TAU),
        Direction::MinAngle => wrap_angle(d),
    }
}

/// The via point Pm of paper §4.1.2: the midpoint of P0P1 displaced by excursion·|P0P1| at
/// +90° (excursion > 0) or −90° (< 0) to the direction P0→P1.
pub fn via_point(p0: &P2, p1: &P2, excursion: f64) -> P2 {
    let d = p1 - p0;
    let mid = p0 + d * 0.5;
    let left = V2::new(-d.y, d.x); // +90°, length |P0P1|
    mid + left * excursion
}

/// The projection of a clicked mid point onto the perpendicular bisector of P0P1: where the
/// via point lands for the excursion synthesized from that click.
#[cfg(test)]
pub fn via_point_for_test(p0: &P2, p1: &P2, mid_click: &P2) -> P2 {
    let d = p1 - p0;
    let mid = p0 + d * 0.5;
    if d.norm_squared() < 1e-18 {
        return mid;
    }
    let left = V2::new(-d.y, d.x) / d.norm();
    mid + left * (mid_click - mid).dot(&left)
}

/// Binds one command to the rope. `held` is the held rope point before the command.
pub fn bind(command: &Command, graph: &KnotGraph, held: Option<&Held>) -> Result<Bound, BindError> {
    match command {
        Command::Grasp(pos) => {
            if held.is_some() {
                return Err(BindError::AlreadyHolding);
            }
            Ok(Bound::Grasp(locate(graph, *pos, "grasp")?))
        }
        Command::Move {
            reference,
            distance,
            theta_deg,
            phi_deg,
            excursion,
            direction,
        } => {
            let held = held.ok_or(BindError::NothingHeld)?;
            let r = locate(graph, *reference, "move")?;
            let theta = theta_deg.to_radians() + if *distance < 0.0 { PI } else { 0.0 };
            let p_r = top(&r.point);
            let destination =
                p_r + unit(r.orientation + theta) * (distance.abs() * r.segment_length);
            let goal_orientation = wrap_angle(r.orientation + phi_deg.to_radians());
            Ok(Bound::Move(BoundMove {
                reference: r,
                start: held.point,
                start_orientation: held.orientation,
                destination,
                goal_orientation,
                via: via_point(&held.point, &destination, *excursion),
                rotation: rotation_for(held.orientation, goal_orientation, *direction),
                direction: *direction,
            }))
        }
        Command::Drop => Ok(Bound::Drop(held.map(|h| h.point))),
        Command::Create => Ok(Bound::Create),
    }
}

/// Binds a whole program against one static rope (no physics): the held point starts at the
/// grasp point and each move starts where the last ended; φ0 is the rope orientation at the
/// grasp point, then the previous goal orientation. Errors name the command's line.
pub fn bind_program(
    program: &Program,
    graph: &KnotGraph,
) -> Result<Vec<(usize, Bound)>, (usize, BindError)> {
    let mut held: Option<Held> = None;
    let mut out = Vec::with_capacity(program.statements.len());
    for st in &program.statements {
        let b = bind(&st.command, graph, held.as_ref()).map_err(|e| (st.line, e))?;
        held = b.held_after(held);
        out.push((st.line, b));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::parametric::parse;

    fn straight() -> KnotGraph {
        KnotGraph::from_centerline(&[P3::new(-0.5, 0.0, 0.0), P3::new(0.5, 0.0, 0.0)]).unwrap()
    }

    #[test]
    fn grasp_on_a_straight_rope() {
        let g = straight();
        let b = bind(
            &Command::Grasp(SegmentPosition {
                segment: 0,
                proportion: 0.25,
            }),
            &g,
            None,
        )
        .unwrap();
        let Bound::Grasp(r) = b else { unreachable!() };
        assert!((r.point - P3::new(-0.25, 0.0, 0.0)).norm() < 1e-12);
        assert!(r.orientation.abs() < 1e-12);
    }

    #[test]
    fn move_geometry_follows_the_paper() {
        let g = straight();
        let p = parse("grasp 0 1\nmove 0 .5 .2 90 180 .5 counterclockwise\n", "t").unwrap();
        let bound = bind_program(&p, &g).unwrap();
        let Bound::Move(m) = bound[1].1 else {
            unreachable!()
        };
        // Reference at the centre; destination 0.2 × 1 m at +90° from +x.
        assert!((m.destination - P2::new(0.0, 0.2)).norm() < 1e-12);
        assert!((m.start - P2::new(0.5, 0.0)).norm() < 1e-12);
        assert!((m.goal_orientation.abs() - PI).abs() < 1e-12);
        assert!((m.rotation - PI).abs() < 1e-12);
        // Pm: midpoint (0.25, 0.1) + 0.5 × (P1−P0) rotated +90°: (−0.5, 0.2)⊥ = (−0.2, −0.5).
        assert!(
            (m.via - P2::new(0.25 - 0.1, 0.1 - 0.25)).norm() < 1e-12,
            "{:?}",
            m.via
        );
    }

    #[test]
    fn rotation_senses() {
        let q = PI / 2.0;
        assert!((rotation_for(0.0, q, Direction::Counterclockwise) - q).abs() < 1e-12);
        assert!((rotation_for(0.0, q, Direction::Clockwise) + 3.0 * q).abs() < 1e-12);
        assert!((rotation_for(0.0, -3.0 * q, Direction::MinAngle) - q).abs() < 1e-12);
        assert_eq!(rotation_for(1.0, 1.0, Direction::Clockwise), 0.0);
        assert_eq!(rotation_for(1.0, 1.0, Direction::Counterclockwise), 0.0);
    }

    #[test]
    fn negative_distance_points_the_other_way() {
        let g = straight();
        let p = parse("grasp 0 1\nmove 0 .5 -.2 90 0 0 min-angle\n", "t").unwrap();
        let Bound::Move(m) = bind_program(&p, &g).unwrap()[1].1 else {
            unreachable!()
        };
        assert!((m.destination - P2::new(0.0, -0.2)).norm() < 1e-12);
    }

    #[test]
    fn missing_segment_names_the_count() {
        let g = straight();
        let p = parse("grasp 3 .5\n", "t").unwrap();
        let (line, e) = bind_program(&p, &g).unwrap_err();
        assert_eq!(line, 1);
        assert_eq!(
            e.to_string(),
            "`grasp` refers to segment 3, but the rope has 1 segment (0 to 0); the knot graph \
             changed or the program expects another crossing"
        );
        let p = parse("move 0 .5 .1 0 0 0 min-angle\n", "t").unwrap();
        assert_eq!(bind_program(&p, &g).unwrap_err().1, BindError::NothingHeld);
    }
}
