//! From commands to motion: binding parametric commands to the rope as it lies (paper §4.1),
//! and the inverse, synthesis, which the graphic editor of paper §5 needs.

mod bind;
pub mod plan;
mod synthesize;

#[cfg(test)]
pub(crate) use bind::via_point_for_test;
pub use bind::{
    BindError, Bound, BoundMove, Held, ORIENTATION_WINDOW_M, RopePoint, bind, bind_program, locate,
    rotation_for, via_point,
};
pub use synthesize::{SynthError, synthesize_grasp, synthesize_move};
