//! The safety check every arm pose passes before anything goes on the line: the tool point
//! inside a configurable table workspace box, the pose within reach, and the joints within
//! their limits (with a margin) in the configuration the planner drives the arm in. Paths of
//! joint-interpolated motions are checked too, because a MOVE between two safe poses can
//! sweep the tool through the table.

use super::kinematics::{Config, IkError, Joints, Puma560, unwrap_toward};
use nalgebra::{Isometry3, Point3};
use serde::{Deserialize, Serialize};
use std::fmt;

/// An axis-aligned box in the table frame (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorkBox {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl WorkBox {
    /// The first axis (0 = x, 1 = y, 2 = z) on which `p` lies outside, if any.
    pub fn outside_axis(&self, p: &Point3<f64>) -> Option<usize> {
        (0..3).find(|&i| p[i] < self.min[i] || p[i] > self.max[i])
    }
}

/// Why a pose or path is unsafe.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnsafePose {
    #[error("tool point {axis} = {value:.3} m is outside the workspace box [{min:.3}, {max:.3}] m")]
    OutsideBox {
        axis: char,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error("pose is out of the arm's reach")]
    OutOfReach,
    #[error(
        "joint {joint} would be at {angle_deg:.1}°, beyond its limits {lower_deg:.1}…{upper_deg:.1}° (with a {margin_deg:.1}° margin) in {config}"
    )]
    JointLimit {
        /// 1–6.
        joint: u8,
        angle_deg: f64,
        lower_deg: f64,
        upper_deg: f64,
        margin_deg: f64,
        config: ConfigName,
    },
    #[error("pose {index} of the path: {reason}")]
    OnPath {
        index: usize,
        reason: Box<UnsafePose>,
    },
    #[error(
        "the joint-interpolated path leaves the workspace at {fraction:.2} of the way: {reason}"
    )]
    PathLeavesBox {
        fraction: f64,
        reason: Box<UnsafePose>,
    },
}

/// A configuration in an error message (`righty-above-noflip`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConfigName(pub Config);

impl fmt::Display for ConfigName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

/// The arm, the box its tool must stay in, the configuration it is driven in, and how far from
/// the joint limits it must keep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Workspace {
    pub robot: Puma560,
    pub work_box: WorkBox,
    pub config: Config,
    /// Clearance kept from every joint limit (rad), so controller round-off and the wrist's
    /// last few degrees are never relied on.
    pub limit_margin: f64,
    /// Sample count for path checks (per joint-interpolated motion).
    pub path_samples: usize,
}

impl Workspace {
    /// `config` is the one the arm is driven in (sent as RIGHTY/ABOVE/FLIP…). Note that a
    /// tool pointing straight down in front of the arm needs `righty-above-flip`: noflip
    /// puts joint 4 at ±180°, beyond its −110…170° range.
    pub fn new(robot: Puma560, work_box: WorkBox, config: Config) -> Workspace {
        Workspace {
            robot,
            work_box,
            config,
            limit_margin: 2f64.to_radians(),
            path_samples: 64,
        }
    }

    /// Checks a tool pose (table frame) and returns the joints that reach it.
    pub fn check_pose(&self, pose: &Isometry3<f64>) -> Result<Joints, UnsafePose> {
        self.check_pose_near(pose, None)
    }

    /// [`check_pose`](Self::check_pose), resolving joint 6's turn and wrist singularities
    /// toward `near` (the joints the arm will be coming from), as the controller does.
    pub fn check_pose_near(
        &self,
        pose: &Isometry3<f64>,
        near: Option<&Joints>,
    ) -> Result<Joints, UnsafePose> {
        self.check_point(&(pose * Point3::origin()))?;
        let sol = self
            .robot
            .ik_config(pose, self.config, near)
            .map_err(|IkError::OutOfReach| UnsafePose::OutOfReach)?;
        self.check_joints(&sol.joints)?;
        Ok(sol.joints)
    }

    /// Joints within the limits less the margin.
    pub fn check_joints(&self, q: &Joints) -> Result<(), UnsafePose> {
        let l = &self.robot.limits;
        let m = self.limit_margin;
        match (0..6).find(|&i| q[i] < l.lower[i] + m || q[i] > l.upper[i] - m) {
            None => Ok(()),
            Some(i) => Err(UnsafePose::JointLimit {
                joint: i as u8 + 1,
                angle_deg: q[i].to_degrees(),
                lower_deg: l.lower[i].to_degrees(),
                upper_deg: l.upper[i].to_degrees(),
                margin_deg: m.to_degrees(),
                config: ConfigName(self.config),
            }),
        }
    }

    fn check_point(&self, p: &Point3<f64>) -> Result<(), UnsafePose> {
        match self.work_box.outside_axis(p) {
            None => Ok(()),
            Some(i) => Err(UnsafePose::OutsideBox {
                axis: ['x', 'y', 'z'][i],
                value: p[i],
                min: self.work_box.min[i],
                max: self.work_box.max[i],
            }),
        }
    }

    /// Checks that the tool point stays in the box all along the joint-interpolated motion
    /// `from → to` (both ends already checked by [`check_pose`](Self::check_pose)).
    pub fn check_joint_path(&self, from: &Joints, to: &Joints) -> Result<(), UnsafePose> {
        let n = self.path_samples.max(1);
        for (k, p) in self.robot.joint_path_points(from, to, n).iter().enumerate() {
            if let Err(e) = self.check_point(p) {
                return Err(UnsafePose::PathLeavesBox {
                    fraction: k as f64 / n as f64,
                    reason: Box::new(e),
                });
            }
        }
        Ok(())
    }

    /// Follows a sequence of tool poses (e.g. a straight line or a carried rope point sampled
    /// finely) on the continuous joint branch from `start` (or from the first pose's own
    /// solution), checking every pose. This is how the planner learns whether a wrist turn fits:
    /// joint 6 is unwrapped sample to sample, so running out of its ±266° shows up as a limit
    /// error instead of a silent 360° jump.
    pub fn track(
        &self,
        start: Option<&Joints>,
        poses: &[Isometry3<f64>],
    ) -> Result<Vec<Joints>, UnsafePose> {
        let mut out: Vec<Joints> = Vec::with_capacity(poses.len());
        for (index, pose) in poses.iter().enumerate() {
            let on_path = |reason: UnsafePose| UnsafePose::OnPath {
                index,
                reason: Box::new(reason),
            };
            let prev = out.last().copied().or(start.copied());
            self.check_point(&(pose * Point3::origin()))
                .map_err(on_path)?;
            let sol = self
                .robot
                .ik_config(pose, self.config, prev.as_ref())
                .map_err(|IkError::OutOfReach| on_path(UnsafePose::OutOfReach))?;
            let q = match prev {
                Some(p) => unwrap_toward(&sol.joints, &p),
                None => sol.joints,
            };
            self.check_joints(&q).map_err(on_path)?;
            out.push(q);
        }
        Ok(out)
    }

    /// How far (rad) joint 6 can still turn from `q` in the positive and the negative sense
    /// before its limit less the margin. With the tool offset along the approach axis, turning
    /// the gripper about its approach axis moves joint 6 alone, so this is the yaw the gripper
    /// has left each way (positive = counterclockwise about the approach axis, which is
    /// clockwise seen from the camera when the tool points down).
    pub fn joint6_headroom(&self, q: &Joints) -> (f64, f64) {
        let l = &self.robot.limits;
        let m = self.limit_margin;
        (
            (l.upper[5] - m - q[5]).max(0.0),
            (q[5] - (l.lower[5] + m)).max(0.0),
        )
    }
}
