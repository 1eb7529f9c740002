//! Safety of arm plans on the real PUMA model: whatever the command and the rope, no pose
//! outside the joint limits or the workspace box is ever planned, and so none reaches the line
//! (the cell sends a plan only when all of it was planned).

use knotwork::cell::puma_model::{PumaArm, cell_robot};
use knotwork::geometry::P3;
use knotwork::knot::KnotGraph;
use knotwork::lang::parametric::{Command, Direction, SegmentPosition};
use knotwork::motion::plan::{ArmOp, ArmState, PlanSettings, plan};
use knotwork::motion::{Bound, bind};
use knotwork::robot::kinematics::QR;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random smooth rope of about 1 m, mostly inside the camera's view.
fn random_rope(rng: &mut ChaCha8Rng) -> Option<KnotGraph> {
    let c: Vec<f64> = (0..6).map(|_| rng.random_range(-0.12..0.12)).collect();
    let rot: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let pts: Vec<P3> = (0..300)
        .map(|i| {
            let t = i as f64 / 299.0;
            let a = std::f64::consts::TAU * t;
            let x = -0.4 + 0.75 * t + c[0] * (2.0 * a).sin() + c[1] * (3.0 * a).cos();
            let y = c[2] * a.sin() + c[3] * (2.0 * a).cos() + c[4] * (4.0 * a).sin();
            let (s, co) = rot.sin_cos();
            P3::new(
                co * x - s * y,
                s * x + co * y,
                0.004 + 0.002 * (1.0 + (9.0 * a + c[5]).sin()),
            )
        })
        .collect();
    KnotGraph::from_centerline(&pts).ok()
}

fn random_command(rng: &mut ChaCha8Rng, segments: usize, holding: bool) -> Command {
    let pos = |rng: &mut ChaCha8Rng| SegmentPosition {
        segment: rng.random_range(0..segments + 1), // sometimes one too many
        proportion: rng.random_range(0.0..=1.0),
    };
    if !holding {
        return Command::Grasp(pos(rng));
    }
    if rng.random_bool(0.2) {
        return Command::Drop;
    }
    Command::Move {
        reference: pos(rng),
        distance: rng.random_range(-0.5..1.5),
        theta_deg: rng.random_range(-180.0..=180.0),
        phi_deg: rng.random_range(-180.0..=180.0),
        excursion: rng.random_range(-1.0..1.0),
        direction: [
            Direction::Clockwise,
            Direction::Counterclockwise,
            Direction::MinAngle,
        ][rng.random_range(0..3)],
    }
}

#[test]
fn ten_thousand_random_commands_never_plan_an_unsafe_pose() {
    let arm = PumaArm::new(cell_robot(), QR);
    let settings = PlanSettings::default();
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let (mut planned, mut refused, mut poses) = (0usize, 0usize, 0usize);
    let mut regrasps = 0;
    while planned + refused < 10_000 {
        let Some(g) = random_rope(&mut rng) else {
            continue;
        };
        let mut state = ArmState::at_home(&arm);
        let mut held = None;
        for _ in 0..8 {
            let cmd = random_command(&mut rng, g.segment_count(), held.is_some());
            let Ok(b) = bind(&cmd, &g, held.as_ref()) else {
                refused += 1;
                continue;
            };
            match plan(&b, None, &state, &arm, &settings) {
                Ok((p, st)) => {
                    planned += 1;
                    regrasps += p.regrasps;
                    for op in &p.ops {
                        if let ArmOp::Move { joints, to, .. } = op {
                            poses += 1;
                            assert!(
                                arm.robot.limits.contains(joints),
                                "{cmd}: joints {joints:?} outside the limits"
                            );
                            assert!(
                                settings.workspace.contains(&to.position),
                                "{cmd}: {to:?} outside the box"
                            );
                            let fk = arm.robot.fk(joints).translation.vector;
                            assert!(
                                (fk - to.position.coords).norm() < 1e-6,
                                "{cmd}: joints do not reach the pose"
                            );
                        }
                    }
                    held = b.held_after(held);
                    if matches!(b, Bound::Drop(_)) {
                        held = None;
                    }
                    state = st;
                }
                Err(_) => refused += 1,
            }
        }
    }
    eprintln!("{planned} planned ({poses} poses, {regrasps} regrasps), {refused} refused");
    assert!(
        planned > 1_000,
        "too few commands could be planned to mean anything: {planned}"
    );
}

#[test]
fn a_long_turn_without_lookahead_is_finished_after_a_reversed_regrasp() {
    let arm = PumaArm::new(cell_robot(), QR);
    let settings = PlanSettings::default();
    let g =
        KnotGraph::from_centerline(&[P3::new(-0.3, 0.0, 0.004), P3::new(0.3, 0.0, 0.004)]).unwrap();
    let st = ArmState::at_home(&arm);
    let mut found_regrasp = false;
    // Try grasp points and turns until the wrist runs out without lookahead; then a regrasp
    // must finish the turn with every joint in range and the rope turned by exactly the turn.
    'outer: for grasp_at in [0.2, 0.5, 0.8] {
        for turn in [350.0f64, -350.0, 300.0, -300.0] {
            let grasp = Command::Grasp(SegmentPosition {
                segment: 0,
                proportion: grasp_at,
            });
            let Ok(Bound::Grasp(r)) = bind(&grasp, &g, None) else {
                panic!()
            };
            let (_, held_state) =
                knotwork::motion::plan::plan_grasp(&r, None, &st, &arm, &settings).unwrap();
            let held = Bound::Grasp(r).held_after(None);
            let dir = if turn > 0.0 {
                Direction::Counterclockwise
            } else {
                Direction::Clockwise
            };
            let phi = knotwork::geometry::wrap_angle(turn.to_radians()).to_degrees();
            let mv = Command::Move {
                reference: SegmentPosition {
                    segment: 0,
                    proportion: 0.5,
                },
                distance: 0.1,
                theta_deg: 90.0,
                phi_deg: phi,
                excursion: 0.0,
                direction: dir,
            };
            let Ok(Bound::Move(m)) = bind(&mv, &g, held.as_ref()) else {
                panic!()
            };
            assert!((m.rotation.to_degrees() - turn).abs() < 1e-6);
            let res = knotwork::motion::plan::plan_move(&m, &held_state, &arm, &settings);
            eprintln!(
                "grasp {grasp_at} turn {turn}: j6 {:.0} -> {:?}",
                held_state.joints[5].to_degrees(),
                res.as_ref()
                    .map(|(p, _)| p.regrasps)
                    .map_err(|e| e.to_string())
            );
            if let Ok((p, after)) = res {
                for op in &p.ops {
                    if let ArmOp::Move { joints, .. } = op {
                        assert!(arm.robot.limits.contains(joints));
                    }
                }
                let end = after.pose.unwrap();
                let rope_heading = end.yaw - after.yaw_offset;
                assert!(
                    knotwork::geometry::wrap_angle(rope_heading - m.goal_orientation).abs() < 1e-6
                );
                if p.regrasps == 1 {
                    found_regrasp = true;
                    break 'outer;
                }
            }
        }
    }
    assert!(
        found_regrasp,
        "no case needed the set-down and reversed re-grasp"
    );
}
