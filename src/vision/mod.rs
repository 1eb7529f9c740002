//! Vision (paper §4.2): from a camera image to the knot graph.
