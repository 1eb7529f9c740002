//! The workbench window as a user drives it (egui_kittest): buttons found by label, clicks on
//! the camera image at given pixels.

use super::{Log, connector};
use egui::{Event, Modifiers, PointerButton, Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use knotwork::geometry::P2;
use knotwork::gui::dialogs::ScriptedDialogs;
use knotwork::gui::{AppOptions, Connectors, Mode, Settings, WorkbenchApp};
use std::time::Duration;

/// The workbench app in `mode`, connecting through `initial`, with scripted dialogs.
pub fn app(ctx: &egui::Context, mode: Mode, initial: knotwork::gui::Connector) -> WorkbenchApp {
    WorkbenchApp::new(
        ctx,
        AppOptions {
            settings: Settings {
                mode,
                ..Settings::default()
            },
            connectors: Connectors::default(),
            initial: Some(initial),
            image: None,
            program: None,
            session: None,
            screenshot: None,
            dialogs: Box::new(ScriptedDialogs::default()),
            setup: None,
        },
    )
}

/// The workbench connected to the test cell (the Figure 2 rope), in `mode`, 1360×860. Draws
/// nothing: needs no GPU.
pub fn harness(mode: Mode, log: &Log) -> Harness<'static, WorkbenchApp> {
    harness_with(mode, log, false)
}

/// [`harness`] rendering through wgpu, for snapshots (needs a Vulkan adapter such as
/// lavapipe: see `tests/gui_snapshots.rs`).
pub fn rendered_harness(mode: Mode, log: &Log) -> Harness<'static, WorkbenchApp> {
    harness_with(mode, log, true)
}

fn harness_with(mode: Mode, log: &Log, rendered: bool) -> Harness<'static, WorkbenchApp> {
    let ctx = egui::Context::default();
    let app = app(&ctx, mode, connector(log.clone()));
    let mut builder = Harness::builder().with_size(Vec2::new(1360.0, 860.0));
    if rendered {
        builder = builder.wgpu();
    }
    let mut h = builder.build_ui_state(|ui, app: &mut WorkbenchApp| app.draw(ui), app);
    settle(&mut h);
    h
}

/// Lets a frame take the input, waits for the cell to answer, then runs until quiet.
pub fn settle(h: &mut Harness<'static, WorkbenchApp>) {
    h.step();
    assert!(h.state_mut().model.wait_idle(Duration::from_secs(5)));
    h.run();
}

pub fn press(h: &mut Harness<'static, WorkbenchApp>, label: &str) {
    h.get_by_label(label).click();
    settle(h);
}

/// A click on the camera image at pixel `px`.
pub fn click_image(h: &mut Harness<'static, WorkbenchApp>, px: P2) {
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

pub fn lines(h: &Harness<'static, WorkbenchApp>) -> Vec<String> {
    h.state()
        .model
        .program_text()
        .lines()
        .map(String::from)
        .collect()
}

/// Points out the figure-eight fragment's first grasp and move on the Figure 2 rope: grasp
/// near the free end, then destination, orientation and mid point, then `direction`.
pub fn grasp_and_move(h: &mut Harness<'static, WorkbenchApp>, direction: &str) {
    let f = super::figure2_frame();
    press(h, "grasp");
    click_image(h, super::rope_pixel(&f, 0, 0.95));
    press(h, "move");
    click_image(h, P2::new(300.0, 300.0));
    click_image(h, P2::new(300.0, 260.0));
    click_image(h, P2::new(420.0, 200.0));
    press(h, direction);
}
