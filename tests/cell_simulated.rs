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
    let (mut c, judge) = ArmWorkcell::connect_simulated_judged(&SimulatedOptions {
        seed: 1,
        ..SimulatedOptions::default()
    })
    .expect("simulated cell starts");
    let p = parse("create\ngrasp 0 .9\nmove 0 .5 .15 90 90 0 min-angle\n", "t").unwrap();
    let cmds: Vec<_> = p.commands().copied().collect();
    c.execute(&cmds[0]).unwrap();
    let before = c.frame().unwrap().graph.clone();
    assert_eq!(before.crossings.len(), 0);
    let g = c.execute_with(&cmds[1], Some(&cmds[2])).unwrap();
    let (held, _) = judge.true_gripper();
    assert!(held > 0, "the gripper closed on nothing");
    let m = c.execute(&cmds[2]).unwrap();
    let Some(knotwork::motion::Bound::Move(bm)) = m.bound else {
        panic!("a move")
    };
    let (_, tool) = judge.true_gripper();
    assert!(
        (top(&tool) - bm.destination).norm() < 0.005,
        "tool at {tool:?}, destination {:?}",
        bm.destination
    );
    // The grasped rope point went with the hand.
    let pts = judge.true_centerline();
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

/// The paper's Figure 3 fragment, run on a rope laid out like its Figure 2.
#[test]
fn figure3_runs_on_a_figure2_rope_and_crosses_the_free_end_over_the_base() {
    let rope = knotwork::knot::load_rope_file(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/ropes/figure2.json"
    )))
    .unwrap();
    let mut c = ArmWorkcell::connect_simulated(&SimulatedOptions {
        start: Some(rope.centerline),
        ..SimulatedOptions::default()
    })
    .unwrap();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/programs/figure3-fragment.knot"
    ))
    .unwrap();
    let p = parse(&text, "figure3").unwrap();
    let mut codes = Vec::new();
    let out = knotwork::cell::runner::run_program(&mut c, &p, |s| {
        if let knotwork::cell::runner::Step::Command { result: Ok(ex), .. } = s
            && let Some(f) = &ex.frame
        {
            codes.push(f.graph.gauss_code());
        }
    });
    assert!(out.failure.is_none(), "{:?} codes {codes:?}", out.failure);
    assert_eq!(out.completed, 8);
    // After the first two moves and the drop, the free end lies across the base: one crossing,
    // the free end over (the rope's second passage).
    assert_eq!(codes.len(), 1);
    let first = codes[0].split(' ').collect::<Vec<_>>();
    assert_eq!(first.len(), 2, "{codes:?}");
    assert!(
        first[0].starts_with('U') && first[1].starts_with('O'),
        "{codes:?}"
    );
    // The crossing survives the rest of the fragment. (Carrying the standing part over the free
    // end does not add its crossing: the standing part lies straight from the pin to the grasp,
    // 0.20 m of rope for 0.20 m, and the move takes the hand 0.22 m from the pin — beyond the
    // rope's reach, so the rope slips from the fingers, as a real one would.)
    let fin = out.final_gauss_code.unwrap();
    assert!(fin.split(' ').count() >= 2, "final {fin}");
}

#[test]
fn vision_is_told_where_the_standing_end_leaves_the_image() {
    for seed in [1, 2, 3, 4] {
        let mut c = cell(seed);
        let hint = c.standing_hint().expect("the simulated cell knows its pin");
        let cam = c.camera().clone();
        let (w, h) = (cam.width as f64 - 1.0, cam.height as f64 - 1.0);
        assert!(
            hint.x <= 0.0 || hint.y <= 0.0 || hint.x >= w || hint.y >= h,
            "seed {seed}: the hint {hint:?} lies on the image border"
        );
        let ex = c
            .execute(&knotwork::lang::parametric::Command::Create)
            .unwrap();
        let g = &ex.frame.unwrap().graph;
        let first = g.segments[0].pixels.as_ref().unwrap()[0];
        assert!(
            (first - hint).norm() < 40.0,
            "seed {seed}: traced from {first:?}, the pin is off the border at {hint:?}"
        );
    }
}

#[test]
fn a_previewed_create_first_moves_the_empty_hand_out_of_view() {
    let mut c = cell(1);
    let p = parse("create\ngrasp 0 .9\ndrop\ncreate\n", "t").unwrap();
    let cmds: Vec<_> = p.commands().copied().collect();
    c.execute(&cmds[0]).unwrap();
    c.preview(&cmds[1]).unwrap();
    c.preview(&cmds[2]).unwrap();
    let pv = c.preview(&cmds[3]).unwrap();
    assert!(
        pv.steps
            .iter()
            .any(|s| s.contains("out of the camera's view")),
        "{:?}",
        pv.steps
    );
    assert_eq!(
        pv.steps.last().map(String::as_str),
        Some("take an image and rebuild the knot graph")
    );
    // The hand's path ends outside the image.
    let end = pv.tool_path_px.last().copied();
    let (w, h) = (c.camera().width as f64, c.camera().height as f64);
    assert!(
        end.is_none_or(|e| e.x < 0.0 || e.y < 0.0 || e.x > w || e.y > h),
        "{end:?}"
    );
}
