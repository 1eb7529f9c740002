use knotwork::cell::{ArmWorkcell, SimulatedOptions, Workcell};
use knotwork::lang::segment_compile::compile_text;
#[test]
fn diag() {
    let c = compile_text("cross over rope from left\n", "x").unwrap();
    let mut cell = ArmWorkcell::connect_simulated(&SimulatedOptions { seed: 2, ..SimulatedOptions::default() }).unwrap();
    let cmds: Vec<_> = c.program.commands().copied().collect();
    for (i, cmd) in cmds.iter().enumerate() {
        let r = cell.execute_with(cmd, cmds.get(i + 1));
        let w = cell.world().unwrap();
        let w = w.lock().unwrap();
        let g = w.gripper_pose();
        eprintln!("{cmd}: ok={} held={} gripper=({:.3},{:.3},{:.3}) yaw {:.1} bound={:?}", r.is_ok(), w.gripper.held.len(), g.position.x, g.position.y, g.position.z, g.yaw.to_degrees(), r.as_ref().ok().and_then(|e| e.bound.map(|b| match b { knotwork::motion::Bound::Move(m) => format!("{:?}->{:?}", m.start, m.destination), knotwork::motion::Bound::Grasp(r) => format!("{:?}", r.point), _ => String::new() })));
        if let Some(f) = &r.as_ref().ok().and_then(|e| e.frame.clone()) { f.image.save(format!("/tmp/diag{i}.png")).unwrap(); }
    }
    let w = cell.world().unwrap();
    let img = knotwork::sim::Renderer::new(knotwork::camera::Camera::default(), Default::default()).render(&w.lock().unwrap());
    img.rgb.save("/tmp/diag_final.png").unwrap();
}
