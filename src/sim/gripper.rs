//! The two-finger parallel gripper.
//!
//! The tool frame has z pointing down (the approach direction), its x axis at `yaw` about the
//! table's z axis, and the fingers closing along its y axis; the tool point lies between the
//! finger tips. Closing takes the strand inside the finger span (|x| ≤ width/2,
//! |y| ≤ opening/2, from just below the tips up the finger length) and holds it rigidly in the
//! tool frame; the rest of the rope follows
//! through the rod's constraints, so held rope trails and turns with the hand. Fingers do not
//! collide with the rope (the arm planner keeps them clear).

use super::contact::V3;
use crate::geometry::P3;
use serde::{Deserialize, Serialize};

/// Where the gripper is: tool point (table frame, m) and yaw about z (rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GripperPose {
    pub position: P3,
    pub yaw: f64,
}

impl GripperPose {
    pub fn new(x: f64, y: f64, z: f64, yaw: f64) -> Self {
        GripperPose {
            position: P3::new(x, y, z),
            yaw,
        }
    }

    /// World position of a point given in the tool frame (x along yaw, y across the jaw,
    /// z up — note: up, not the tool's approach axis, so offsets read as heights).
    pub fn to_world(&self, local: &V3) -> V3 {
        let (s, c) = self.yaw.sin_cos();
        self.position.coords
            + V3::new(
                c * local.x - s * local.y,
                s * local.x + c * local.y,
                local.z,
            )
    }

    /// Tool-frame coordinates (as in [`GripperPose::to_world`]) of a world point.
    pub fn to_local(&self, p: &V3) -> V3 {
        let (s, c) = self.yaw.sin_cos();
        let d = p - self.position.coords;
        V3::new(c * d.x + s * d.y, -s * d.x + c * d.y, d.z)
    }

    /// Linear interpolation of position and yaw (yaw not wrapped: a caller turning the wrist
    /// through more than π in steps gets exactly that).
    pub fn lerp(&self, to: &GripperPose, f: f64) -> GripperPose {
        GripperPose {
            position: self.position + (to.position - self.position) * f,
            yaw: self.yaw + (to.yaw - self.yaw) * f,
        }
    }
}

/// The gripper: pose, jaw state and what it holds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Gripper {
    pub pose: GripperPose,
    /// Gap between the open fingers (m).
    pub opening: f64,
    /// Finger width along the tool x axis (m): how much rope a grasp takes.
    pub finger_width: f64,
    /// Finger length above the tips (m).
    pub finger_length: f64,
    pub closed: bool,
    /// Held particles and their tool-frame offsets.
    pub held: Vec<(usize, [f64; 3])>,
}

impl Default for Gripper {
    fn default() -> Self {
        Gripper {
            // Parked beyond the top of the default view.
            pose: GripperPose::new(0.0, 0.6, 0.3, 0.0),
            opening: 0.04,
            finger_width: 0.025,
            finger_length: 0.05,
            closed: false,
            held: Vec::new(),
        }
    }
}

impl Gripper {
    /// Particles the fingers would take if they closed now, with their tool-frame offsets.
    /// `radius` is the rope's radius: a rope lying just below the tips is still taken.
    ///
    /// One strand is taken: the contiguous run of particles inside the finger span around the
    /// particle nearest the tool point. (Taking a second strand lying under it at a crossing
    /// would weld two strands together.) Offsets are kept as found, so closing moves nothing.
    pub fn grasp_candidates(&self, x: &[V3], radius: f64) -> Vec<(usize, [f64; 3])> {
        let half_w = self.finger_width / 2.0;
        let half_gap = self.opening / 2.0;
        let inside = |p: &V3| {
            let l = self.pose.to_local(p);
            l.x.abs() <= half_w
                && l.y.abs() <= half_gap + radius
                && l.z >= -(radius + 0.005)
                && l.z <= self.finger_length
        };
        let Some(centre) = (0..x.len()).filter(|&i| inside(&x[i])).min_by(|&a, &b| {
            let da = (x[a] - self.pose.position.coords).norm_squared();
            let db = (x[b] - self.pose.position.coords).norm_squared();
            da.total_cmp(&db)
        }) else {
            return Vec::new();
        };
        let mut lo = centre;
        while lo > 0 && inside(&x[lo - 1]) {
            lo -= 1;
        }
        let mut hi = centre;
        while hi + 1 < x.len() && inside(&x[hi + 1]) {
            hi += 1;
        }
        (lo..=hi)
            .map(|i| {
                let l = self.pose.to_local(&x[i]);
                (i, [l.x, l.y, l.z])
            })
            .collect()
    }
}
