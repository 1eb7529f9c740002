//! The knot-tying languages: the parametric language of paper §4.1 and the segment-level
//! language of paper §6.
