//! The primitives later work depends on (issue 4), driving the gripper directly: a free end
//! carried over a segment lands over it; a segment lifted over the free end lands over it (the
//! free end under); an overhand knot pulled tight stays an overhand knot.

use knotwork::camera::Camera;
use knotwork::geometry::P3;
use knotwork::knot::KnotGraph;
use knotwork::sim::{Edge, GripperPose, RopeSpec, Table, World};

/// A 1 m 6 mm nylon rope: up the left (x = −0.1), right, down, and back left so the free end's
/// tip lies about 4 cm right of the first leg, at y = −0.135. No crossings.
fn hook_world(pinned: bool) -> World {
    let spec = RopeSpec::preset("nylon-6mm").unwrap();
    let r = spec.diameter / 2.0;
    let table = Table::with_standing_edge(&Camera::default(), Edge::Bottom);
    let path = [
        P3::new(-0.1, table.min_y - 0.02, r),
        P3::new(-0.1, -0.38, r),
        // A bump for slack: the standing end is pinned, so lifting a taut leg would pull
        // the rope out of the fingers.
        P3::new(-0.16, -0.30, r),
        P3::new(-0.1, -0.22, r),
        P3::new(-0.1, 0.1, r),
        P3::new(0.05, 0.1, r),
        P3::new(0.05, -0.135, r),
        P3::new(-0.08, -0.135, r),
    ];
    let mut w = World::new(spec, &path, Some(100), table, pinned).unwrap();
    w.settle();
    assert_eq!(w.knot_graph().unwrap().crossings.len(), 0);
    w
}

/// Grasps the rope at particle `k` (fingers across the rope), lifts it 5 cm, carries it to
/// (x, y), lowers it to 1.5 diameters above the rope's rest height and drops it.
fn carry(w: &mut World, k: usize, x: f64, y: f64) {
    let n = w.rope.segments();
    let p = w.rope.x[k];
    let t = w.rope.x[(k + 1).min(n)] - w.rope.x[k.saturating_sub(1)];
    let yaw = t.y.atan2(t.x);
    let d = w.diameter();
    w.gripper.pose = GripperPose::new(p.x, p.y, p.z + 0.05, yaw);
    w.set_gripper_pose(w.gripper.pose);
    w.move_gripper(GripperPose::new(p.x, p.y, p.z, yaw), 0.2);
    assert!(w.close_gripper() >= 2, "the fingers take the rope");
    w.move_gripper(GripperPose::new(p.x, p.y, p.z + 0.05, yaw), 0.2);
    w.move_gripper(GripperPose::new(x, y, p.z + 0.05, yaw), 0.2);
    w.move_gripper(GripperPose::new(x, y, p.z + 1.5 * d, yaw), 0.1);
    w.open_gripper();
    w.gripper.pose.position.z = 0.3;
    w.set_gripper_pose(w.gripper.pose);
    w.settle();
}

/// Whether the free end's passage (the later one along the rope) is over at crossing 1.
fn free_end_over(g: &KnotGraph) -> bool {
    let later = g
        .passages
        .iter()
        .filter(|p| p.crossing == 1)
        .max_by(|a, b| a.arc_length.total_cmp(&b.arc_length))
        .unwrap();
    later.over
}

#[test]
fn carrying_the_free_end_over_a_segment_makes_one_crossing_with_the_free_end_over() {
    let mut w = hook_world(true);
    let n = w.rope.segments();
    carry(&mut w, n - 1, -0.17, -0.135);
    let g = w.knot_graph().unwrap();
    assert_eq!(g.crossings.len(), 1, "gauss code {}", g.gauss_code());
    assert!(free_end_over(&g), "gauss code {}", g.gauss_code());
    assert_eq!(w.stats.pass_throughs, 0);
    assert!(
        w.stats.max_stretch < 0.01,
        "stretch {}",
        w.stats.max_stretch
    );
    assert!(
        w.stats.max_penetration < 0.1 * w.diameter(),
        "{}",
        w.stats.max_penetration
    );
}

#[test]
fn lifting_a_segment_over_the_free_end_makes_one_crossing_with_the_free_end_under() {
    // Standing end free: lifting the first leg draws rope from the standing side.
    let mut w = hook_world(false);
    // The first leg's particle level with the free end's tip.
    let k = (0..w.rope.segments())
        .min_by(|&a, &b| {
            let da = (w.rope.x[a] - nalgebra::Vector3::new(-0.1, -0.135, 0.0))
                .xy()
                .norm();
            let db = (w.rope.x[b] - nalgebra::Vector3::new(-0.1, -0.135, 0.0))
                .xy()
                .norm();
            da.total_cmp(&db)
        })
        .unwrap();
    assert!(k < 50, "a particle of the first leg, got {k}");
    carry(&mut w, k, 0.0, -0.14);
    let g = w.knot_graph().unwrap();
    assert_eq!(g.crossings.len(), 1, "gauss code {}", g.gauss_code());
    assert!(!free_end_over(&g), "gauss code {}", g.gauss_code());
    assert_eq!(w.stats.pass_throughs, 0);
    assert_eq!(w.stats.slips, 0);
    assert!(
        w.stats.max_stretch < 0.01,
        "stretch {}",
        w.stats.max_stretch
    );
}

/// An open overhand knot: a trefoil (x = sin t + 2 sin 2t, y = cos t − 2 cos 2t,
/// z = −sin 3t) cut at a lobe's outer tip, with straight tails running off both ways.
fn overhand_path(d: f64) -> Vec<P3> {
    let (s, zs) = (0.015, 2.0 * d);
    let tc = std::f64::consts::FRAC_PI_3;
    let delta = 0.25;
    let f = |t: f64| {
        P3::new(
            s * (t.sin() + 2.0 * (2.0 * t).sin()),
            s * (t.cos() - 2.0 * (2.0 * t).cos()),
            d / 2.0 + zs * (1.0 - (3.0 * t).sin()) / 2.0,
        )
    };
    let m = 600;
    let knot: Vec<P3> = (0..=m)
        .map(|i| f(tc + delta + (std::f64::consts::TAU - 2.0 * delta) * i as f64 / m as f64))
        .collect();
    let dir = |a: &P3, b: &P3| {
        let v = b - a;
        nalgebra::Vector3::new(v.x, v.y, 0.0).normalize()
    };
    // Tails run radially out from the cut lobe's tip.
    let o = P3::new(0.0, 0.0, knot[0].z);
    let start_dir = dir(&o, &knot[0]);
    let o = P3::new(0.0, 0.0, knot[m].z);
    let end_dir = dir(&o, &knot[m]);
    let mut path: Vec<P3> = (1..=30)
        .rev()
        .map(|i| {
            let mut p = knot[0] + start_dir * (0.01 * i as f64);
            p.z = d / 2.0;
            p
        })
        .collect();
    path.extend(knot.iter().copied());
    path.extend((1..=40).map(|i| {
        let mut p = knot[m] + end_dir * (0.01 * i as f64);
        p.z = d / 2.0;
        p
    }));
    path
}

#[test]
fn an_overhand_knot_pulled_tight_stays_an_overhand_knot() {
    let spec = RopeSpec::preset("nylon-6mm").unwrap();
    let d = spec.diameter;
    let path = overhand_path(d);
    let tied = KnotGraph::from_centerline(&path).unwrap();
    assert_eq!(tied.crossings.len(), 3, "{}", tied.gauss_code());
    let table = Table::for_camera(&Camera::default(), 0.4);
    let mut w = World::new(spec, &path, Some(150), table, true).unwrap();
    w.settle_for(1.0);
    let before = w.knot_graph().unwrap().gauss_code();
    assert_eq!(before, tied.gauss_code());
    // Pull the free end 4 cm straight away from the knot, slowly, then let go.
    let n = w.rope.segments();
    let p = w.rope.x[n - 1];
    let away = (w.rope.x[n] - w.rope.x[n - 10]).xy().normalize();
    let yaw = away.y.atan2(away.x);
    w.gripper.pose = GripperPose::new(p.x, p.y, p.z, yaw);
    w.set_gripper_pose(w.gripper.pose);
    assert!(w.close_gripper() >= 2);
    w.move_gripper(
        GripperPose::new(p.x + away.x * 0.04, p.y + away.y * 0.04, p.z, yaw),
        0.02,
    );
    w.open_gripper();
    let t0 = w.time;
    while w.time - t0 < 10.0 {
        w.step(0.02);
    }
    let after = w.knot_graph().unwrap();
    assert_eq!(after.gauss_code(), tied.gauss_code());
    assert_eq!(w.stats.pass_throughs, 0);
    assert!(
        w.stats.max_penetration < 0.1 * d,
        "penetration {}",
        w.stats.max_penetration
    );
}

/// A bench rope (1 m, 1 cm, 80 g) laid in an S of 12 cm bends on a table, standing end free.
fn bent_world() -> World {
    let spec = RopeSpec::preset("bench").unwrap();
    let r = spec.diameter / 2.0;
    let table = Table::for_camera(&Camera::default(), 0.4);
    let rad = 0.12;
    let mut path = Vec::new();
    // Two half turns of opposite sense, 0.377 m each, then straight on.
    for i in 0..=100 {
        let a = std::f64::consts::PI * i as f64 / 100.0;
        path.push(P3::new(-0.2 + rad - rad * a.cos(), rad * a.sin(), r));
    }
    for i in 1..=100 {
        let a = std::f64::consts::PI * i as f64 / 100.0;
        path.push(P3::new(-0.2 + 3.0 * rad - rad * a.cos(), -rad * a.sin(), r));
    }
    path.push(P3::new(-0.2 + 4.0 * rad, 0.3, r));
    let mut w = World::new(spec, &path, Some(100), table, false).unwrap();
    let took = w.settle_for(10.0);
    assert!(took < 10.0, "the rope comes to rest ({took} s)");
    // Slower than settling's 2 mm/s, the last creep dies out within a few seconds.
    let t0 = w.time;
    while w.time - t0 < 3.0 {
        w.step(0.01);
    }
    w
}

fn max_moved(a: &World, b: &World) -> f64 {
    a.rope
        .x
        .iter()
        .zip(&b.rope.x)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max)
}

#[test]
fn a_bent_rope_at_rest_stays_put_whatever_the_substep() {
    let rest = bent_world();
    // Still an S: its ends well short of the rope's length apart.
    let n = rest.rope.segments();
    let span = (rest.rope.x[n] - rest.rope.x[0]).norm();
    assert!(span < 0.8, "span {span}");
    for max_substep in [0.002, 0.0002] {
        let mut w = rest.clone();
        w.params.max_substep = max_substep;
        let t0 = w.time;
        while w.time - t0 < 2.0 {
            w.step(0.01);
        }
        let moved = max_moved(&w, &rest);
        assert!(moved < 0.5e-3, "max_substep {max_substep}: moved {moved} m");
    }
}

#[test]
fn a_dropped_rope_lands_in_its_shape_and_stays_there() {
    let rest = bent_world();
    let d = rest.diameter();
    // Lift the resting rope 1.5 diameters and let it fall.
    let mut w = rest.clone();
    for p in w.rope.x.iter_mut() {
        p.z += 1.5 * d;
    }
    w.settle_for(5.0);
    let landed = rest
        .rope
        .x
        .iter()
        .zip(&w.rope.x)
        .map(|(p, q)| (p - q).xy().norm())
        .fold(0.0, f64::max);
    // In the 55 ms of the fall no friction holds what the bending of the rope at rest pushed
    // against it (up to μ·g per unit mass), so it lands a few millimetres off.
    assert!(landed < 8.0e-3, "landed {landed} m from where it lay");
    let before = w.clone();
    let t0 = w.time;
    while w.time - t0 < 2.0 {
        w.step(0.01);
    }
    let crept = max_moved(&w, &before);
    assert!(crept < 0.5e-3, "crept {crept} m");
    assert_eq!(w.stats.pass_throughs, 0);
}
