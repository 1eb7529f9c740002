//! The PUMA 560 as the planner sees it, and where it stands in the simulated cell.
//!
//! The base stands beyond the camera's view on the table's near side (y < 0), facing the table,
//! with a 0.2 m gripper on the flange. That placement was chosen by scanning base positions with
//! the closed-form IK: it reaches the whole central area (|x| < 0.31 m, |y| < 0.25 m) with the
//! tool pointing down at every yaw, and about 82% of the camera's 0.9 m × 0.675 m view; the far
//! corners are beyond a PUMA's reach and are refused by the planner with the reason.

use crate::motion::plan::{ArmModel, Joints, ToolPose};
use crate::robot::kinematics::{Config, Puma560};
use crate::sim::GripperPose;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The simulated cell's arm: base at (0, −0.5, −0.1) m facing +y, 0.2 m tool.
pub fn cell_robot() -> Puma560 {
    Puma560 {
        base: Isometry3::from_parts(
            Translation3::new(0.0, -0.5, -0.1),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
        ),
        tool: Isometry3::translation(0.0, 0.0, 0.2),
        ..Puma560::bare()
    }
}

/// The tool frame of a planner pose: approach (z) down at the table, x along `yaw`, fingers
/// closing along y.
pub fn tool_isometry(p: &ToolPose) -> Isometry3<f64> {
    let (s, c) = p.yaw.sin_cos();
    let m = Matrix3::new(c, s, 0.0, s, -c, 0.0, 0.0, 0.0, -1.0);
    Isometry3::from_parts(
        Translation3::from(p.position.coords),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m)),
    )
}

/// The gripper pose (position and yaw of the tool x axis) of a tool frame.
pub fn gripper_pose(iso: &Isometry3<f64>) -> GripperPose {
    let x = iso.rotation * Vector3::x();
    let t = iso.translation.vector;
    GripperPose::new(t.x, t.y, t.z, x.y.atan2(x.x))
}

/// The arm for the planner: IK near the current joints, within the limits.
#[derive(Clone, Debug)]
pub struct PumaArm {
    pub robot: Puma560,
    pub home: Joints,
}

impl PumaArm {
    pub fn new(robot: Puma560, home: Joints) -> Self {
        PumaArm { robot, home }
    }
}

fn distance(a: &Joints, b: &Joints) -> f64 {
    // Wrist joints move fast and cheaply; the big joints count more.
    const W: [f64; 6] = [3.0, 3.0, 2.0, 1.0, 1.0, 1.0];
    (0..6).map(|i| W[i] * (a[i] - b[i]).abs()).sum()
}

impl ArmModel for PumaArm {
    fn solve_near(&self, pose: &ToolPose, near: &Joints, switch: bool) -> Result<Joints, String> {
        let iso = tool_isometry(pose);
        let mut best: Option<(f64, Joints)> = None;
        let mut outside: Option<String> = None;
        // The configuration the arm is in first; another only when that one cannot reach.
        let current = Puma560::config_of(near);
        let mut configs = vec![current];
        configs.extend(Config::all().into_iter().filter(|c| *c != current));
        for (k, c) in configs.iter().enumerate() {
            let Ok(sol) = self.robot.ik_config(&iso, *c, Some(near)) else {
                continue;
            };
            if sol.within_limits {
                let d = distance(&sol.joints, near) + if k == 0 || !switch { 0.0 } else { 100.0 };
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, sol.joints));
                }
            } else if outside.is_none()
                && let Some(j) = self.robot.limits.first_violation(&sol.joints)
            {
                outside = Some(format!(
                    "joint {} would be at {:.0}°, past its limit",
                    j + 1,
                    sol.joints[j].to_degrees()
                ));
            }
        }
        match best {
            Some((_, q)) => Ok(q),
            None => Err(outside.unwrap_or_else(|| "out of the arm's reach".to_string())),
        }
    }

    fn home(&self) -> Joints {
        self.home
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::P3;

    #[test]
    fn tool_frames_round_trip_through_the_gripper_pose() {
        let p = ToolPose {
            position: P3::new(0.1, -0.05, 0.02),
            yaw: 2.5,
        };
        let g = gripper_pose(&tool_isometry(&p));
        assert!((g.position - p.position).norm() < 1e-12);
        assert!((g.yaw - 2.5).abs() < 1e-12);
        // Approach axis down.
        let z = tool_isometry(&p).rotation * Vector3::z();
        assert!((z + Vector3::z()).norm() < 1e-12);
    }

    #[test]
    fn the_cell_arm_reaches_the_centre_at_every_yaw_and_turns_the_wrist_continuously() {
        let arm = PumaArm::new(cell_robot(), crate::robot::kinematics::QR);
        let at = |yaw: f64| ToolPose {
            position: P3::new(0.0, 0.0, 0.06),
            yaw,
        };
        // Every yaw is reachable from home.
        for k in 0..36 {
            let yaw = k as f64 * 10f64.to_radians();
            let solved = arm.solve_near(&at(yaw), &arm.home, true);
            assert!(solved.is_ok(), "yaw {k}0°: {solved:?}");
            let q = solved.unwrap_or_default();
            assert!((arm.robot.fk(&q).translation.vector - at(yaw).position.coords).norm() < 1e-9);
        }
        // Turning in 10° steps, each solved near the last, the wrist follows continuously for at
        // least half a turn; where it runs out, the jump shows (the planner's cue to re-grasp).
        let mut q = arm.solve_near(&at(0.0), &arm.home, true).unwrap();
        let mut reached = 0;
        for k in 1..=36 {
            let next = arm
                .solve_near(&at(k as f64 * 10f64.to_radians()), &q, false)
                .unwrap();
            if (0..6).any(|j| (next[j] - q[j]).abs() > 0.6) {
                break;
            }
            reached = k * 10;
            q = next;
        }
        assert!(reached >= 180, "the wrist followed only {reached}°");
    }

    #[test]
    fn far_corners_are_refused_with_a_reason() {
        let arm = PumaArm::new(cell_robot(), crate::robot::kinematics::QR);
        let e = arm
            .solve_near(
                &ToolPose {
                    position: P3::new(0.45, 0.34, 0.004),
                    yaw: 0.0,
                },
                &arm.home,
                true,
            )
            .unwrap_err();
        assert!(e.contains("reach") || e.contains("limit"), "{e}");
    }
}
