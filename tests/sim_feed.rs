//! The standing end gives rope (issue 25, item 5: a cell a user would build). As the paper's
//! rope trailed off the table, the cell's rope runs off the table's edge from a reserve, so a
//! standing part lying taut from the edge can still be lifted over the end.

use knotwork::camera::Camera;
use knotwork::sim::{FEED_RESERVE_M, GripperPose, RopeSpec, StartOptions, World};

/// Grasps the rope `arc` metres from the pin, lifts it 5 cm and swings it 5 cm aside, at
/// 5 cm/s. Returns the world after.
fn lift_standing_part(mut w: World, arc: f64) -> World {
    let k = (arc / w.rope.rest).round() as usize;
    let p = w.rope.x[k];
    let along = w.rope.x[k + 1] - w.rope.x[k - 1];
    let yaw = along.y.atan2(along.x);
    let side = nalgebra::Vector3::new(-along.y, along.x, 0.0).normalize();
    w.gripper.pose = GripperPose::new(p.x, p.y, p.z, yaw);
    w.set_gripper_pose(w.gripper.pose);
    assert!(w.close_gripper() >= 2, "the fingers take the rope");
    let up = GripperPose::new(p.x, p.y, p.z + 0.05, yaw);
    w.move_gripper(up, 0.05);
    let q = p + side * 0.05;
    w.move_gripper(GripperPose::new(q.x, q.y, p.z + 0.05, yaw), 0.05);
    w
}

fn start(seed: u64) -> World {
    let spec = RopeSpec::preset("nylon-6mm").unwrap();
    World::random_start(spec, seed, &StartOptions::default()).unwrap()
}

#[test]
fn a_standing_part_lifted_near_the_edge_draws_rope_over_it_and_stays_held() {
    let cam = Camera::default();
    for seed in [1, 2, 3] {
        let w = start(seed);
        let pin = w.anchor.unwrap();
        let w = lift_standing_part(w, 0.2);
        assert_eq!(w.stats.slips, 0, "seed {seed}: the hand kept hold");
        assert!(!w.gripper.held.is_empty(), "seed {seed}: still held");
        let moved = (w.anchor.unwrap() - pin).norm();
        let left = w.feed.unwrap().left;
        assert!(
            moved > 0.001,
            "seed {seed}: the edge gave {:.1} mm",
            moved * 1e3
        );
        assert!(
            (moved - (FEED_RESERVE_M - left)).abs() < 1e-9,
            "seed {seed}: the reserve counts what was given"
        );
        assert!(
            w.rope.max_stretch() < 0.01,
            "seed {seed}: {}",
            w.rope.max_stretch()
        );
        // The standing end stays out of the camera's view.
        let a = w.anchor.unwrap();
        let px = cam.project(&knotwork::geometry::P3::from(a)).unwrap();
        let inside =
            (0.0..cam.width as f64).contains(&px.x) && (0.0..cam.height as f64).contains(&px.y);
        assert!(
            !inside,
            "seed {seed}: the standing end came into view at {px:?}"
        );
    }
}

#[test]
fn without_the_reserve_the_same_lift_slips_from_the_fingers() {
    let mut slipped = 0;
    for seed in [1, 2, 3] {
        let mut w = start(seed);
        w.feed = None;
        let w = lift_standing_part(w, 0.2);
        slipped += usize::from(w.stats.slips > 0);
    }
    assert!(
        slipped >= 2,
        "the fast pin should make the lift slip: {slipped}/3"
    );
}
