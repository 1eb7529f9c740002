//! knotwork — a workbench for programming a robot arm to tie knots in rope.
//!
//! A reproduction of Hopcroft, Kearney and Krafft, "A Case Study of Flexible Object
//! Manipulation" (1991). See `ARCHITECTURE.md` for how the paper's parts map to modules.
//! The core (everything here but `gui`) never depends on the GUI.

pub mod camera;
pub mod cell;
pub mod cli;
pub mod geometry;
pub mod gui;
pub mod knot;
pub mod lang;
pub mod motion;
pub mod robot;
pub mod session;
pub mod sim;
pub mod tying;
pub mod vision;
