//! The simulated world as the simulated controller's cell: the arm's tool moves the gripper
//! through the rope physics, sampled at 100 Hz of simulated time, and OPENI/CLOSEI open and
//! close the fingers on the rope.

use super::puma_model::gripper_pose;
use crate::geometry::wrap_angle;
use crate::robot::controller::{Cell, ToolMotion};
use crate::sim::{GripperPose, World};
use nalgebra::Isometry3;
use std::sync::{Arc, Mutex};

/// Physics frame while the arm moves (s).
const FRAME_S: f64 = 0.01;

/// A shared world driven by the controller; the camera renders the same world between commands.
#[derive(Clone, Debug)]
pub struct WorldCell {
    pub world: Arc<Mutex<World>>,
}

impl WorldCell {
    pub fn new(world: World) -> Self {
        WorldCell {
            world: Arc::new(Mutex::new(world)),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, World> {
        self.world.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// The gripper pose of a tool frame with its yaw unwrapped next to `previous`, so a turn of the
/// wrist past ±180° is followed, not jumped.
pub fn unwrapped(iso: &Isometry3<f64>, previous: &GripperPose) -> GripperPose {
    let mut g = gripper_pose(iso);
    g.yaw = previous.yaw + wrap_angle(g.yaw - previous.yaw);
    g
}

impl Cell for WorldCell {
    fn move_tool(&mut self, motion: &ToolMotion<'_>) {
        let mut w = self.lock();
        let steps = (motion.duration_s / FRAME_S).ceil().max(1.0) as usize;
        let dt = motion.duration_s / steps as f64;
        for k in 1..=steps {
            let pose = unwrapped(&motion.pose_at(k as f64 / steps as f64), &w.gripper_pose());
            w.set_gripper_pose(pose);
            if dt > 0.0 {
                w.step(dt);
            } else {
                w.gripper.pose = pose;
            }
        }
    }

    fn gripper(&mut self, close: bool, tool_pose: &Isometry3<f64>, _time_s: f64) {
        let mut w = self.lock();
        let pose = unwrapped(tool_pose, &w.gripper_pose());
        w.set_gripper_pose(pose);
        w.step(FRAME_S);
        if close {
            w.close_gripper();
        } else {
            w.open_gripper();
        }
        // The fingers take a moment; let the rope follow.
        for _ in 0..10 {
            w.step(FRAME_S);
        }
    }
}
