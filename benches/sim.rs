//! Criterion benches of the simulated cell: one 100 Hz frame of the 100-segment benchmark rope
//! being carried (self-contact on), and one 640×480 render.

use criterion::{Criterion, criterion_group, criterion_main};
use knotwork::camera::Camera;
use knotwork::sim::{Edge, GripperPose, RenderOptions, Renderer, RopeSpec, StartOptions, World};

fn carried_world() -> World {
    let opts = StartOptions {
        segments: Some(100),
        edge: Some(Edge::Bottom),
        table_margin: Some(1.0),
        ..StartOptions::default()
    };
    let mut w = World::random_start(RopeSpec::preset("bench").unwrap(), 1, &opts).unwrap();
    let p = w.rope.x[70];
    w.gripper.pose = GripperPose::new(p.x, p.y, p.z, 0.0);
    w.set_gripper_pose(w.gripper.pose);
    w.close_gripper();
    w.move_gripper(GripperPose::new(p.x, p.y, p.z + 0.05, 0.0), 0.2);
    w
}

fn bench(c: &mut Criterion) {
    let mut w = carried_world();
    let mut up = true;
    c.bench_function("sim_step_10ms_100_segments_carried", |b| {
        b.iter(|| {
            let mut pose = w.gripper_pose();
            pose.position.z += if up { 0.002 } else { -0.002 };
            if pose.position.z > 0.12 {
                up = false;
            } else if pose.position.z < 0.03 {
                up = true;
            }
            w.set_gripper_pose(pose);
            w.step(0.01);
        })
    });
    let world = World::random_start(
        RopeSpec::preset("nylon-6mm").unwrap(),
        2,
        &StartOptions::default(),
    )
    .unwrap();
    let r = Renderer::new(Camera::default(), RenderOptions::default());
    c.bench_function("render_640x480", |b| b.iter(|| r.render(&world)));
}

criterion_group!(benches, bench);
criterion_main!(benches);
