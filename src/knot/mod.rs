//! The knot data type of paper §4: the rope as a graph whose edges are uncrossed segments
//! numbered from the standing end and whose vertices are crossings and the two ends.

mod graph;
pub mod identity;
mod rope_file;

pub use graph::{Crossing, GraphError, KnotGraph, OverRule, Passage, RawCrossing, Segment, Vertex};
pub use identity::{BothClosures, Closure, Identification, identify, identify_both};
pub use rope_file::{RopeFile, RopeFileError, load_rope_file, parse_rope_json};
