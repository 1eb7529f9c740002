//! The workbench window driven like a user drives it (egui_kittest: no display, no GPU):
//! buttons found by label, clicks on the camera image at rope pixels, the synthesized
//! command text checked exactly.

mod gui_common;

use egui::{Event, Modifiers, PointerButton, Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use gui_common::{Log, connector, figure2_frame, rope_pixel};
use knotwork::geometry::{P2, V2};
use knotwork::gui::dialogs::ScriptedDialogs;
use knotwork::gui::{AppOptions, Connectors, Mode, Settings, WorkbenchApp};
use std::time::Duration;

fn harness(mode: Mode, log: &Log) -> Harness<'static, WorkbenchApp> {
    let ctx = egui::Context::default();
    let app = WorkbenchApp::new(
        &ctx,
        AppOptions {
            settings: Settings {
                mode,
                ..Settings::default()
            },
            connectors: Connectors::default(),
            initial: Some(connector(log.clone())),
            image: None,
            program: None,
            session: None,
            screenshot: None,
            dialogs: Box::new(ScriptedDialogs::default()),
            setup: None,
        },
    );
    let mut h = Harness::builder()
        .with_size(Vec2::new(1360.0, 860.0))
        .build_ui_state(|ui, app: &mut WorkbenchApp| app.draw(ui), app);
    settle(&mut h);
    h
}

/// Lets a frame take the input, waits for the cell to answer, then runs until quiet.
fn settle(h: &mut Harness<'static, WorkbenchApp>) {
    h.step();
    assert!(h.state_mut().model.wait_idle(Duration::from_secs(5)));
    h.run();
}

fn press(h: &mut Harness<'static, WorkbenchApp>, label: &str) {
    h.get_by_label(label).click();
    settle(h);
}

/// A click on the camera image at pixel `px`.
fn click_image(h: &mut Harness<'static, WorkbenchApp>, px: P2) {
    let pos: Pos2 = h.state().image_to_screen(px).expect("the image is shown");
    h.event(Event::PointerMoved(pos));
    for pressed in [true, false] {
        h.event(Event::PointerButton {
            pos,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        });
    }
    settle(h);
}

fn lines(h: &Harness<'static, WorkbenchApp>) -> Vec<String> {
    h.state()
        .model
        .program_text()
        .lines()
        .map(String::from)
        .collect()
}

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
    let f = figure2_frame();
    press(&mut h, "grasp");
    click_image(&mut h, rope_pixel(&f, 0, 0.95));
    press(&mut h, "move");
    click_image(&mut h, P2::new(300.0, 300.0));
    click_image(&mut h, P2::new(300.0, 260.0));
    click_image(&mut h, P2::new(420.0, 200.0));
    press(&mut h, "clockwise");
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
