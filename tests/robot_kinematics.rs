//! PUMA 560 kinematics: the toolbox's named poses, configuration naming, limits, base and tool,
//! and the FK∘IK round trip on 100 000 random in-limit configurations.

// Joint vectors are compared index by index on purpose: the index is the joint number.
#![allow(clippy::needless_range_loop)]

use knotwork::robot::kinematics::{D1, QN, QR, QS, QZ};
use knotwork::robot::{Arm, Config, Elbow, JointLimits, Joints, Puma560, Wrist};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::FRAC_1_SQRT_2;

fn assert_pose(t: &Isometry3<f64>, p: [f64; 3], r: Matrix3<f64>) {
    let got = t.translation.vector;
    assert!(
        (got - Vector3::from(p)).norm() < 1e-9,
        "position {got:?} != {p:?}"
    );
    let rot = t.rotation.to_rotation_matrix().into_inner();
    assert!((rot - r).norm() < 1e-9, "rotation {rot} != {r}");
}

/// Ry(90°): the approach axis along +x.
fn ry90() -> Matrix3<f64> {
    Matrix3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0)
}

// Toolbox values (Corke, d1 = 0) plus our d1 on z:
// qz → (0.4521, −0.15005, 0.4318), qr → (0.0203, −0.15005, 0.8636),
// qs → (0.8636, −0.15005, −0.0203) with R = Ry(90°), qn → (0.5963, −0.15005, −0.01435), Ry(90°).
#[test]
fn qz_is_the_l_shape() {
    let t = Puma560::fk_flange(&QZ);
    assert_pose(&t, [0.4521, -0.15005, D1 + 0.4318], Matrix3::identity());
    assert_pose(&t, [0.4521, -0.15005, 1.1036], Matrix3::identity());
}

#[test]
fn qr_is_straight_up() {
    let t = Puma560::fk_flange(&QR);
    assert_pose(&t, [0.0203, -0.15005, 1.5354], Matrix3::identity());
}

#[test]
fn qs_is_stretched_along_x() {
    let t = Puma560::fk_flange(&QS);
    assert_pose(&t, [0.8636, -0.15005, 0.6515], ry90());
}

#[test]
fn qn_is_the_nominal_pose() {
    let t = Puma560::fk_flange(&QN);
    let x = (2.0 * 0.4318 - 0.0203) * FRAC_1_SQRT_2;
    let z = 0.6718 - 0.0203 * FRAC_1_SQRT_2;
    assert!((x - 0.596_303_2).abs() < 1e-6);
    assert!((z - 0.657_445_7).abs() < 1e-6);
    assert_pose(&t, [x, -0.15005, z], ry90());
}

#[test]
fn named_poses_have_the_expected_configurations() {
    assert_eq!(Puma560::config_of(&QN).to_string(), "righty-above-noflip");
    // At qz the forearm points up from a horizontal upper arm: the elbow is below the
    // shoulder–wrist line.
    assert_eq!(Puma560::config_of(&QZ).to_string(), "righty-below-noflip");
    let mut q = QN;
    q[4] = -q[4];
    assert_eq!(Puma560::config_of(&q).wrist, Wrist::Flip);
}

#[test]
fn ik_of_qn_gives_eight_solutions_one_of_them_qn() {
    let robot = Puma560::bare();
    let pose = robot.fk(&QN);
    let sols = robot.ik(&pose);
    assert_eq!(sols.len(), 8);
    let names: Vec<String> = sols.iter().map(|s| s.config.to_string()).collect();
    assert_eq!(
        names,
        [
            "righty-above-noflip",
            "righty-above-flip",
            "righty-below-noflip",
            "righty-below-flip",
            "lefty-above-noflip",
            "lefty-above-flip",
            "lefty-below-noflip",
            "lefty-below-flip"
        ]
    );
    for s in &sols {
        let t = robot.fk(&s.joints);
        assert!((t.translation.vector - pose.translation.vector).norm() < 1e-9);
        assert_eq!(Puma560::config_of(&s.joints), s.config, "{}", s.config);
        assert_eq!(s.within_limits, robot.limits.contains(&s.joints));
    }
    let first = sols[0].joints;
    for i in 0..6 {
        assert!((first[i] - QN[i]).abs() < 1e-12, "joint {i}: {}", first[i]);
    }
    // qn's elbow is at −180°, within −225…45; the flip twin has θ5 = −45°.
    assert!(sols[0].within_limits);
    assert!((sols[1].joints[4] + QN[4]).abs() < 1e-12);
}

#[test]
fn some_configurations_are_outside_the_limits() {
    let robot = Puma560::bare();
    // Joint 1 at 0.5 rad: the lefty solutions need joint 1 near −172°, beyond ±160°.
    let q: Joints = [0.5, 0.3, -2.0, 0.2, 0.8, 0.1];
    let sols = robot.ik(&robot.fk(&q));
    assert_eq!(sols.len(), 8);
    let lefty: Vec<_> = sols.iter().filter(|s| s.config.arm == Arm::Lefty).collect();
    assert!(lefty.iter().all(|s| !s.within_limits), "{lefty:?}");
    assert!(sols.iter().any(|s| s.within_limits));
}

#[test]
fn unreachable_pose_has_no_solution() {
    let robot = Puma560::bare();
    let far = Isometry3::translation(2.0, 0.0, 0.7);
    assert!(robot.ik(&far).is_empty());
    // Inside the shoulder-offset cylinder (|p_xy| < d3).
    let inside = Isometry3::translation(0.05, 0.0, 1.0);
    assert!(robot.ik(&inside).is_empty());
}

#[test]
fn limits_are_the_design_values() {
    let l = JointLimits::puma560();
    let lo: Vec<f64> = l.lower.iter().map(|v| v.to_degrees()).collect();
    let hi: Vec<f64> = l.upper.iter().map(|v| v.to_degrees()).collect();
    for (a, b) in lo
        .iter()
        .zip([-160.0, -45.0, -225.0, -110.0, -100.0, -266.0])
    {
        assert!((a - b).abs() < 1e-9);
    }
    for (a, b) in hi.iter().zip([160.0, 225.0, 45.0, 170.0, 100.0, 266.0]) {
        assert!((a - b).abs() < 1e-9);
    }
    // Joint 2 at 200° is within −45…225 even though it wraps to −160°.
    let q: Joints = [0.0, 200f64.to_radians(), -1.0, 0.3, 0.5, 0.2];
    let robot = Puma560::bare();
    let s = robot
        .ik_config(&robot.fk(&q), Puma560::config_of(&q), None)
        .expect("reachable");
    assert!(s.within_limits);
    assert!((s.joints[1] - q[1]).abs() < 1e-9, "{}", s.joints[1]);
}

#[test]
fn joint_six_turn_is_chosen_near_the_reference() {
    let robot = Puma560::bare();
    let mut q = QN;
    q[5] = 250f64.to_radians();
    let pose = robot.fk(&q);
    let c = Puma560::config_of(&q);
    let plain = robot.ik_config(&pose, c, None).expect("reachable");
    assert!((plain.joints[5].to_degrees() + 110.0).abs() < 1e-9);
    let near = robot.ik_config(&pose, c, Some(&q)).expect("reachable");
    assert!((near.joints[5].to_degrees() - 250.0).abs() < 1e-9);
}

#[test]
fn base_and_tool_are_applied() {
    let base = Isometry3::from_parts(
        Translation3::new(-0.6, 0.2, -0.3),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7),
    );
    let tool = Isometry3::translation(0.0, 0.0, 0.12);
    let robot = Puma560 {
        base,
        tool,
        limits: JointLimits::puma560(),
    };
    let t = robot.fk(&QN);
    assert!(
        (t.translation.vector - (base * Puma560::fk_flange(&QN) * tool).translation.vector).norm()
            < 1e-12
    );
    // The tool is 0.12 m along the flange approach axis (+x at qn, before the base rotation).
    let flange = base * Puma560::fk_flange(&QN);
    let d = t.translation.vector - flange.translation.vector;
    assert!((d - base.rotation * Vector3::new(0.12, 0.0, 0.0)).norm() < 1e-12);
    let s = robot
        .ik_config(&t, Config::DEFAULT, None)
        .expect("reachable");
    for i in 0..6 {
        assert!((s.joints[i] - QN[i]).abs() < 1e-9);
    }
    let pts = robot.link_points(&QN);
    assert!((pts[7].coords - t.translation.vector).norm() < 1e-12);
    assert!((pts[0].coords - base.translation.vector).norm() < 1e-12);
}

#[test]
fn fk_ik_round_trip_on_100k_random_configurations() {
    let robot = Puma560::bare();
    let lim = robot.limits;
    let mut rng = ChaCha8Rng::seed_from_u64(560);
    let mut joint_checked = 0;
    for n in 0..100_000 {
        let q: Joints = std::array::from_fn(|i| rng.random_range(lim.lower[i]..=lim.upper[i]));
        let pose = robot.fk(&q);
        let config = Puma560::config_of(&q);
        let s = robot
            .ik_config(&pose, config, Some(&q))
            .unwrap_or_else(|e| panic!("{q:?}: {e}"));
        let back = robot.fk(&s.joints);
        let dp = (back.translation.vector - pose.translation.vector).norm();
        let dr = (back.rotation.to_rotation_matrix().into_inner()
            - pose.rotation.to_rotation_matrix().into_inner())
        .norm();
        assert!(dp < 1e-9 && dr < 1e-9, "{q:?}: dp {dp:e} dr {dr:e}");
        assert_eq!(Puma560::config_of(&s.joints), config, "{q:?}");
        // Joints are unique only away from the wrist, shoulder and elbow singularities.
        let q23 = q[1] + q[2];
        let reach = 0.4318 * q[1].cos() + 0.0203 * q23.cos() - 0.4318 * q23.sin();
        let gamma = q[2] + 0.4318f64.atan2(0.0203);
        if q[4].sin().abs() > 1e-4 && reach.abs() > 1e-4 && gamma.sin().abs() > 1e-4 {
            joint_checked += 1;
            assert!(s.within_limits, "{q:?} → {:?}", s.joints);
            for i in 0..6 {
                let d = knotwork::geometry::wrap_angle(s.joints[i] - q[i]);
                assert!(d.abs() < 1e-9, "{q:?}: joint {i} off by {d:e}");
            }
        }
        if n % 100 == 0 {
            let all = robot.ik(&pose);
            assert_eq!(all.len(), 8);
            for s in all {
                let back = robot.fk(&s.joints);
                assert!((back.translation.vector - pose.translation.vector).norm() < 1e-9);
            }
        }
    }
    assert!(joint_checked > 99_000, "only {joint_checked} checked");
}

#[test]
fn config_order_is_stable() {
    let all = Config::all();
    assert_eq!(all[0], Config::DEFAULT);
    assert_eq!(
        all[7],
        Config {
            arm: Arm::Lefty,
            elbow: Elbow::Below,
            wrist: Wrist::Flip
        }
    );
}
