//! The simulated cell of paper §2: one rope on a table trailing off its edge, a two-finger
//! gripper, and an overhead camera — the embedded default that every trial runs on.
//!
//! - [`rope`]: the rod (XPBD, capsule segments), [`contact`]: rope–rope contact and the
//!   pass-through guard, [`world`]: table, gripper, stepping, random starts,
//!   [`presets`]: ropes, [`render`]: the overhead camera's RGB and depth images.
//!
//! A typical use, as the arm controller drives it:
//! ```
//! use knotwork::sim::{GripperPose, RopeSpec, StartOptions, World};
//! let mut w = World::random_start(RopeSpec::preset("nylon-6mm")?, 7, &StartOptions::default())?;
//! let p = w.centerline()[60];
//! w.move_gripper(GripperPose::new(p.x, p.y, 0.05, 0.0), 1.0);
//! w.move_gripper(GripperPose::new(p.x, p.y, p.z, 0.0), 0.2);
//! assert!(w.close_gripper() > 0);
//! w.move_gripper(GripperPose::new(p.x, p.y, 0.1, 0.0), 0.2);
//! w.open_gripper();
//! w.settle();
//! assert_eq!(w.stats.pass_throughs, 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod bench;
pub mod contact;
pub mod gap;
pub mod gripper;
pub mod presets;
pub mod render;
pub mod rope;
pub mod world;

pub use gap::PhysicalDraw;
pub use gripper::{Gripper, GripperPose};
pub use presets::{PRESET_NAMES, RopeSpec};
pub use render::{Frame, RenderOptions, Renderer};
pub use rope::Rope;
pub use world::{
    Edge, FEED_RESERVE_M, Feed, PassThrough, SimParams, SimStats, StartOptions, Table, World,
};

/// The camera the renderer uses: the one type shared with vision.
pub mod camera {
    pub use crate::camera::Camera;
    pub use crate::sim::render::{Frame, RenderOptions, Renderer};
}

/// What can go wrong setting up the simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("unknown rope preset `{name}`; known presets: {known}")]
    UnknownPreset { name: String, known: String },
    #[error("invalid rope: {0}")]
    InvalidSpec(String),
    #[error("no unknotted starting shape fits the camera's view for seed {seed}")]
    NoStartState { seed: u64 },
}
