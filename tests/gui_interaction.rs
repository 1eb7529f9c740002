//! The workbench window driven like a user drives it (egui_kittest: no display, no GPU):
//! buttons found by label, clicks on the camera image at rope pixels, the synthesized
//! command text checked exactly.

mod gui_common;

use egui::Modifiers;
use gui_common::window::{click_image, grasp_and_move, harness, lines, press, settle};
use gui_common::{Log, figure2_frame, rope_pixel};
use knotwork::geometry::{P2, V2};
use knotwork::gui::Mode;

#[test]
fn clicking_near_the_rope_prints_a_grasp() {
    let log = Log::default();
    let mut h = harness(Mode::Execute, &log);
    let f = figure2_frame();
    press(&mut h, "grasp");
    assert_eq!(h.state().model.waiting_for(), "grasp: click near the rope");
    click_image(&mut h, rope_pixel(&f, 0, 0.95) + V2::new(2.0, 4.0));
    // 2 px along the rope moves the nearest contour point: .95 → .947.
    assert_eq!(lines(&h), vec!["grasp 0 .947"]);
    assert_eq!(log.lock().unwrap().clone(), vec!["execute grasp 0 .947"]);
}

#[test]
fn a_point_and_click_figure_eight_fragment() {
    let log = Log::default();
    let mut h = harness(Mode::Execute, &log);
    let f = figure2_frame();
    // grasp near the free end
    press(&mut h, "grasp");
    click_image(&mut h, rope_pixel(&f, 0, 0.95));
    // move: destination across the base, orientation point, mid point, direction
    press(&mut h, "move");
    click_image(&mut h, P2::new(300.0, 300.0));
    click_image(&mut h, P2::new(300.0, 260.0));
    click_image(&mut h, P2::new(420.0, 200.0));
    press(&mut h, "counterclockwise");
    press(&mut h, "drop");
    press(&mut h, "create");
    press(&mut h, "grasp");
    click_image(&mut h, rope_pixel(&f, 0, 0.5));
    press(&mut h, "move");
    click_image(&mut h, P2::new(250.0, 200.0));
    click_image(&mut h, P2::new(290.0, 200.0));
    click_image(&mut h, P2::new(260.0, 240.0));
    press(&mut h, "min-angle");
    press(&mut h, "drop");
    let expect = vec![
        "grasp 0 .95",
        "move 0 .465 .015 90 90 .498 counterclockwise",
        "drop",
        "create",
        "grasp 0 .5",
        "move 0 1 .106 24 180 .105 min-angle",
        "drop",
    ];
    assert_eq!(lines(&h), expect);
    let executed: Vec<String> = expect.iter().map(|c| format!("execute {c}")).collect();
    assert_eq!(log.lock().unwrap().clone(), executed);
    assert!(
        h.state().model.last_error.is_none(),
        "{:?}",
        h.state().model.last_error
    );
}

#[test]
fn preview_sends_nothing_and_draws_the_motion() {
    let log = Log::default();
    let mut h = harness(Mode::Preview, &log);
    grasp_and_move(&mut h, "clockwise");
    assert!(h.state().model.preview.is_some());
    press(&mut h, "drop");
    let calls = log.lock().unwrap().clone();
    assert!(calls.iter().all(|c| c.starts_with("preview ")), "{calls:?}");
    assert_eq!(calls.len(), 3);
    assert_eq!(lines(&h).len(), 3);
}

#[test]
fn the_mode_buttons_and_shortcuts_switch_modes() {
    let log = Log::default();
    let mut h = harness(Mode::Execute, &log);
    press(&mut h, "Preview");
    assert_eq!(h.state().model.settings.mode, Mode::Preview);
    h.key_press_modifiers(Modifiers::COMMAND, egui::Key::M);
    settle(&mut h);
    assert_eq!(h.state().model.settings.mode, Mode::Execute);
    // G starts a grasp when no text field has focus.
    h.key_press(egui::Key::G);
    settle(&mut h);
    assert_eq!(h.state().model.waiting_for(), "grasp: click near the rope");
    h.key_press(egui::Key::Escape);
    settle(&mut h);
    assert_eq!(h.state().model.pointing, knotwork::gui::Pointing::Idle);
}

#[test]
fn a_session_recorded_by_run_replays_in_the_window() {
    use knotwork::session::{CellSettings, CommandRecord, Session};
    let root = tempfile::tempdir().unwrap();
    // Recorded as `knotwork run --session demo` records it: one format for both.
    let mut s = Session::create(
        root.path(),
        Some("demo"),
        CellSettings::Simulated {
            seed: 1,
            rope: "nylon-6mm".into(),
        },
        None,
        "create\ngrasp 0 .5\ncreate\n",
    )
    .unwrap();
    let f = figure2_frame();
    let mut dark = f.image.clone();
    dark.pixels_mut().for_each(|p| p.0 = [0, 0, 0]);
    let record = |s: &mut Session, index: usize, text: &str, frame: Option<String>| {
        s.record(CommandRecord {
            index,
            text: text.into(),
            clicks: vec![],
            started: 0.0,
            finished: 1.0,
            outcome: "ok".into(),
            preview: false,
            frame,
            gauss_code: None,
            transcript: vec![],
        })
        .unwrap();
    };
    let first = s.add_frame(&f.image).unwrap();
    record(&mut s, 1, "create", Some(first));
    record(&mut s, 2, "grasp 0 .5", None);
    let second = s.add_frame(&dark).unwrap();
    record(&mut s, 3, "create", Some(second));

    let log = Log::default();
    let mut h = harness(Mode::Execute, &log);
    h.state_mut().open_replay(&root.path().join("demo"));
    settle(&mut h);
    let replay = h.state().replay.as_ref().expect("the session opened");
    assert_eq!(replay.session.data.commands.len(), 3);
    assert_eq!((replay.at, replay.frame_shown), (0, Some(0)));
    press(&mut h, "next command >");
    press(&mut h, "next command >");
    let replay = h.state().replay.as_ref().unwrap();
    assert_eq!(
        (replay.at, replay.frame_shown),
        (2, Some(1)),
        "the third command shows the frame it took"
    );
    assert!(h.state().model.last_error.is_none());
}
