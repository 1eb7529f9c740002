//! The workspace safety check: box, reach, limits with margin, and joint-interpolated paths.

use knotwork::robot::kinematics::QN;
use knotwork::robot::workspace::{UnsafePose, WorkBox, Workspace};
use knotwork::robot::{Config, Puma560, Wrist};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

/// The bare arm with a 0.1 m tool, and a box around the region in front of it.
fn ws() -> Workspace {
    let robot = Puma560 {
        tool: Isometry3::translation(0.0, 0.0, 0.1),
        ..Puma560::bare()
    };
    Workspace::new(
        robot,
        WorkBox {
            min: [0.2, -0.5, 0.1],
            max: [0.9, 0.5, 1.2],
        },
        Config {
            wrist: Wrist::Flip,
            ..Config::DEFAULT
        },
    )
}

/// Tool pointing straight down at (x, y, z), yawed by `yaw`.
fn down(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI),
    )
}

#[test]
fn a_pose_in_the_box_gives_its_joints() {
    let w = ws();
    let pose = down(0.5, 0.0, 0.3, 0.0);
    let q = w.check_pose(&pose).expect("safe");
    let back = w.robot.fk(&q);
    assert!((back.translation.vector - pose.translation.vector).norm() < 1e-9);
    assert_eq!(Puma560::config_of(&q), w.config);
}

#[test]
fn outside_the_box_names_the_axis() {
    let w = ws();
    let e = w
        .check_pose(&down(0.5, 0.0, 0.05, 0.0))
        .expect_err("below the box");
    assert_eq!(
        e,
        UnsafePose::OutsideBox {
            axis: 'z',
            value: 0.05,
            min: 0.1,
            max: 1.2
        }
    );
    assert_eq!(
        e.to_string(),
        "tool point z = 0.050 m is outside the workspace box [0.100, 1.200] m"
    );
}

#[test]
fn out_of_reach_inside_a_big_box() {
    let mut w = ws();
    w.work_box = WorkBox {
        min: [-5.0; 3],
        max: [5.0; 3],
    };
    assert_eq!(
        w.check_pose(&down(2.0, 0.0, 0.3, 0.0)),
        Err(UnsafePose::OutOfReach)
    );
}

#[test]
fn joint_limits_keep_a_margin() {
    let mut w = ws();
    w.work_box = WorkBox {
        min: [-5.0; 3],
        max: [5.0; 3],
    };
    w.config = Config::DEFAULT;
    // Joint 5 at 99°: inside the ±100° limit but not the 2° margin.
    let mut q = QN;
    q[4] = 99f64.to_radians();
    let e = w.check_pose(&w.robot.fk(&q)).expect_err("margin");
    match &e {
        UnsafePose::JointLimit {
            joint, angle_deg, ..
        } => {
            assert_eq!(*joint, 5);
            assert!((angle_deg - 99.0).abs() < 1e-6);
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("joint 5 would be at 99.0°"), "{e}");
    q[4] = 97f64.to_radians();
    assert!(w.check_pose(&w.robot.fk(&q)).is_ok());
}

#[test]
fn a_joint_path_that_dips_out_of_the_box_is_caught() {
    let w = ws();
    let a = w.check_pose(&down(0.5, -0.3, 0.12, 0.0)).expect("a");
    let b = w.check_pose(&down(0.5, 0.3, 0.12, 0.0)).expect("b");
    // A joint-interpolated sweep swings the tool out along an arc round joint 1 (radius
    // ≈ 0.58 m at the ends), not along the straight line x = 0.5.
    assert_eq!(w.check_joint_path(&a, &b), Ok(()));
    let mut tight = w;
    tight.work_box.max[0] = 0.52;
    match tight.check_joint_path(&a, &b) {
        Err(UnsafePose::PathLeavesBox { fraction, reason }) => {
            assert!(fraction > 0.0 && fraction < 0.5, "{fraction}");
            assert!(matches!(*reason, UnsafePose::OutsideBox { axis: 'x', .. }));
        }
        other => panic!("{other:?}"),
    }
    // Staying put is always fine.
    assert_eq!(w.check_joint_path(&a, &a), Ok(()));
    let pts = w.robot.joint_path_points(&a, &b, 10);
    assert_eq!(pts.len(), 11);
    assert!((pts[0].y + 0.3).abs() < 1e-9 && (pts[10].y - 0.3).abs() < 1e-9);
}

#[test]
fn pointing_down_in_front_needs_the_flipped_wrist() {
    let mut w = ws();
    w.config = Config::DEFAULT;
    match w.check_pose(&down(0.5, 0.0, 0.3, 0.0)) {
        Err(UnsafePose::JointLimit {
            joint, angle_deg, ..
        }) => {
            assert_eq!(joint, 4);
            assert!((angle_deg.abs() - 180.0).abs() < 1e-6, "{angle_deg}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn tracking_a_wrist_turn_runs_out_of_joint_six() {
    let w = ws();
    let q0 = w.check_pose(&down(0.5, 0.0, 0.3, 0.0)).expect("start");
    let (pos, neg) = w.joint6_headroom(&q0);
    // Joint 6 has (266 − 2)° each side of zero in all, split by where it starts (≈ 17° here,
    // so ≈ 247° one way and ≈ 281° the other).
    assert!((pos + neg - 528f64.to_radians()).abs() < 1e-9);
    let least = pos.min(neg).to_degrees();
    assert!(least > 240.0 && least < 255.0, "{least}");
    // Turn the gripper about the vertical by 260° in 1° steps: the continuous branch needs
    // joint 6 to travel 260°, which fits one way but not the other.
    let turn: Vec<Isometry3<f64>> = (0..=260)
        .map(|d| down(0.5, 0.0, 0.3, (d as f64).to_radians()))
        .collect();
    let back: Vec<Isometry3<f64>> = (0..=260)
        .map(|d| down(0.5, 0.0, 0.3, -(d as f64).to_radians()))
        .collect();
    let a = w.track(Some(&q0), &turn);
    let b = w.track(Some(&q0), &back);
    // Exactly one sense fits, the one with more headroom.
    assert!(a.is_ok() != b.is_ok(), "{a:?} {b:?}");
    let (ok, fail) = if a.is_ok() { (a, b) } else { (b, a) };
    let path = ok.expect("fits");
    assert_eq!(path.len(), 261);
    for k in 1..path.len() {
        assert!((path[k][5] - path[k - 1][5]).abs() < 2f64.to_radians());
    }
    assert!((path[260][5] - path[0][5]).abs() > 259f64.to_radians());
    match fail {
        Err(UnsafePose::OnPath { index, reason }) => {
            // It fails one step past the headroom.
            assert!(
                (index as f64 - least.ceil()).abs() <= 1.0,
                "{index} vs {least}"
            );
            assert!(
                matches!(*reason, UnsafePose::JointLimit { joint: 6, .. }),
                "{reason:?}"
            );
        }
        other => panic!("{other:?}"),
    }
}
