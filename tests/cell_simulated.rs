//! The simulated cell end to end: serial client → pseudo-terminal → simulated controller →
//! rope physics → rendered camera → vision.

use knotwork::cell::{ArmWorkcell, SimulatedOptions, Workcell};
use knotwork::geometry::{P2, top};
use knotwork::lang::parametric::parse;

fn cell(seed: u64) -> ArmWorkcell {
    ArmWorkcell::connect_simulated(&SimulatedOptions {
        seed,
        ..SimulatedOptions::default()
    })
    .expect("simulated cell starts")
}

#[test]
fn grasp_and_move_carry_the_rope_point_to_the_destination() {
    let mut c = cell(1);
    let p = parse("create\ngrasp 0 .9\nmove 0 .5 .15 90 90 0 min-angle\n", "t").unwrap();
    let cmds: Vec<_> = p.commands().copied().collect();
    c.execute(&cmds[0]).unwrap();
    let before = c.frame().unwrap().graph.clone();
    assert_eq!(before.crossings.len(), 0);
    let g = c.execute_with(&cmds[1], Some(&cmds[2])).unwrap();
    let world = c.world().unwrap();
    let held = world.lock().unwrap().gripper.held.len();
    assert!(held > 0, "the gripper closed on nothing");
    let m = c.execute(&cmds[2]).unwrap();
    let Some(knotwork::motion::Bound::Move(bm)) = m.bound else {
        panic!("a move")
    };
    let w = world.lock().unwrap();
    let tool = w.gripper_pose().position;
    assert!(
        (top(&tool) - bm.destination).norm() < 0.005,
        "tool at {tool:?}, destination {:?}",
        bm.destination
    );
    // The grasped rope point went with the hand.
    let pts = w.centerline();
    let nearest = pts
        .iter()
        .map(|q| (top(q) - bm.destination).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest < 0.01,
        "no rope within 1 cm of the destination ({nearest} m)"
    );
    let _ = (g, P2::origin());
}
