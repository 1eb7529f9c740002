//! The planner's rope: a physics world built from what the camera saw, never from the
//! simulator's state.
//!
//! Vision gives the centreline in the table frame and, at every crossing, which strand is over.
//! The belief world lays the nominal rope (the cell's preset, not the drawn one) along that
//! centreline, raises each over strand by a diameter at its crossing so contact holds it there,
//! runs it from the image border to the clamp the cell's set-up names, and lets it settle.

use crate::geometry::P3;
use crate::knot::KnotGraph;
use crate::sim::{Feed, RopeSpec, Table, World};

/// What the planner knows of the cell besides its images: set-up facts a real cell's operator
/// would measure once (where the standing end is clamped, the table's extent, the rope bought).
#[derive(Clone, Debug)]
pub struct CellDescription {
    /// Where the standing end is clamped (table frame, m), if it is.
    pub clamp: Option<P3>,
    /// How the clamped end gives rope when pulled (the line it is drawn in along and the
    /// reserve), if it does. The belief takes the whole reserve as still there: what was
    /// drawn already is not seen.
    pub feed: Option<Feed>,
    /// The table top the rope lies on.
    pub table: Table,
    /// The rope as bought: the preset, not the rope as it happens to be today.
    pub rope: RopeSpec,
}

/// Why no belief could be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BeliefError {
    #[error("the observed rope has too few points ({0}) to model")]
    TooShort(usize),
    #[error("the rope model could not be built: {0}")]
    Model(String),
}

/// Arc-length half-widths of the bump that lifts an over strand at a crossing, in diameters,
/// tried in turn until the settled belief keeps the observed code.
const BUMP_HALF_WIDTHS_D: [f64; 3] = [2.0, 3.5, 1.2];

/// The centreline the belief rope is laid along: the clamp, then the observed centreline at
/// rest height, over strands raised at their crossings.
pub fn belief_path(graph: &KnotGraph, cell: &CellDescription) -> Vec<P3> {
    belief_path_with(graph, cell, BUMP_HALF_WIDTHS_D[0])
}

fn belief_path_with(graph: &KnotGraph, cell: &CellDescription, bump_d: f64) -> Vec<P3> {
    let d = cell.rope.diameter;
    let line = &graph.centerline;
    let cum = line.cumulative();
    let over_at: Vec<f64> = graph
        .passages
        .iter()
        .filter(|p| p.over)
        .map(|p| p.arc_length)
        .collect();
    let half = bump_d * d;
    let mut path: Vec<P3> = Vec::with_capacity(line.len() + 1);
    if let (Some(clamp), Some(first)) = (cell.clamp, line.points().first())
        && (clamp.xy() - first.xy()).norm() > 0.005
    {
        path.push(clamp);
    }
    for (p, s) in line.points().iter().zip(cum) {
        let lift = over_at
            .iter()
            .map(|c| (1.0 - (s - c).abs() / half).max(0.0))
            .fold(0.0, f64::max);
        path.push(P3::new(p.x, p.y, d / 2.0 + lift * d));
    }
    path
}

/// A settled physics world of the rope as observed. The over strands are raised with bumps of
/// a few widths in turn until the settled rope keeps the code vision saw (a short end lying
/// over a strand can slide off a bump that is too narrow or too wide); if none does, the
/// first is returned.
pub fn belief_world(graph: &KnotGraph, cell: &CellDescription) -> Result<World, BeliefError> {
    let seen = graph.gauss_code();
    let mut first = None;
    for bump in BUMP_HALF_WIDTHS_D {
        let w = belief_world_with(graph, cell, bump)?;
        if w.knot_graph().is_ok_and(|g| g.gauss_code() == seen) {
            return Ok(w);
        }
        first.get_or_insert(w);
    }
    first.ok_or(BeliefError::TooShort(0))
}

fn belief_world_with(
    graph: &KnotGraph,
    cell: &CellDescription,
    bump_d: f64,
) -> Result<World, BeliefError> {
    let path = belief_path_with(graph, cell, bump_d);
    if path.len() < 2 {
        return Err(BeliefError::TooShort(path.len()));
    }
    let length: f64 = path.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let mut spec = cell.rope.clone();
    // The rope beyond the clamp is not modelled: the mass goes with the length seen.
    spec.mass *= (length / spec.length).clamp(0.05, 2.0);
    spec.length = length;
    let segments = ((length / spec.diameter.max(0.01)).round() as usize).clamp(30, 400);
    let mut w = World::new(
        spec,
        &path,
        Some(segments),
        cell.table,
        cell.clamp.is_some(),
    )
    .map_err(|e| BeliefError::Model(e.to_string()))?;
    w.feed = cell.feed.filter(|_| cell.clamp.is_some());
    // As long as a prediction settles its end state: a belief that would come apart at
    // rest shows it here, not in the first candidate's outcome.
    w.settle_for(3.0);
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;

    fn cell() -> CellDescription {
        CellDescription {
            clamp: Some(P3::new(-0.5, 0.0, 0.003)),
            feed: None,
            table: Table::for_camera(&Camera::default(), 0.4),
            rope: RopeSpec::preset("nylon-6mm").unwrap(),
        }
    }

    #[test]
    fn a_crossing_seen_is_a_crossing_believed_with_the_same_code() {
        // A trochoid with one loop; rising, so the later passage is over.
        let pts: Vec<P3> = (0..=300)
            .map(|i| {
                let u = std::f64::consts::PI * (1.0 + 2.0 * i as f64 / 300.0);
                P3::new(
                    -0.3 + 0.05 * u - 0.08 * u.sin(),
                    -0.08 * u.cos(),
                    0.002 + 0.002 * i as f64 / 300.0,
                )
            })
            .collect();
        let g = KnotGraph::from_centerline(&pts).unwrap();
        assert_eq!(g.crossings.len(), 1, "{}", g.gauss_code());
        let w = belief_world(&g, &cell()).unwrap();
        let believed = w.knot_graph().unwrap();
        assert_eq!(believed.gauss_code(), g.gauss_code());
        // The clamp is where the belief's standing end is held.
        assert!((w.centerline()[0] - P3::new(-0.5, 0.0, 0.003)).norm() < 1e-9);
    }
}
