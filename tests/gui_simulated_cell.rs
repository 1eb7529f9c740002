//! The workbench model on the real simulated cell — physics, camera, vision and the simulated
//! PUMA controller behind a pseudo-terminal, the same client `knotwork run` uses — with no
//! window: pointing in Preview puts nothing on the line; in Execute the same click goes out
//! as VAL II and the arm really takes the rope.

mod gui_common;

use gui_common::rope_pixel;
use knotwork::cell::{ArmWorkcell, SimulatedOptions, Workcell};
use knotwork::gui::{Connectors, Mode, Model, Settings};
use std::time::Duration;

/// Connected and with a first image taken, as `knotwork gui` starts.
fn on_the_simulated_cell() -> Model {
    let mut m = Model::new(
        Settings {
            mode: Mode::Execute,
            ..Settings::default()
        },
        Connectors::default(),
        Box::new(|| {}),
    );
    m.connect_with(Box::new(|| {
        ArmWorkcell::connect_simulated(&SimulatedOptions::default())
            .map(|c| Box::new(c) as Box<dyn Workcell>)
    }));
    assert!(m.wait_idle(Duration::from_secs(120)), "connected in time");
    assert!(m.is_connected(), "{:?}", m.last_error);
    m.create();
    assert!(m.wait_idle(Duration::from_secs(120)), "first image in time");
    m
}

#[test]
fn preview_sends_nothing_and_execute_sends_the_same_grasp_as_val_ii() {
    let mut m = on_the_simulated_cell();
    m.set_mode(Mode::Preview);
    let frame = m
        .frame()
        .cloned()
        .expect("the first image is traced on connect");
    assert!(frame.graph.segment_count() >= 1);
    let before = m.transcript.clone();
    assert!(!before.is_empty(), "connecting talks to the controller");

    m.start_grasp();
    m.click_image(rope_pixel(&frame, 0, 0.8));
    assert!(m.wait_idle(Duration::from_secs(60)));
    assert!(
        m.program_text().starts_with("create\ngrasp 0 .8"),
        "{}",
        m.program_text()
    );
    let (_, preview) = m.preview.as_ref().expect("the grasp is previewed");
    assert!(
        !preview.tool_path_px.is_empty(),
        "the projected motion is drawn"
    );
    m.drop_rope();
    assert!(m.wait_idle(Duration::from_secs(60)));
    assert_eq!(m.transcript, before, "Preview put nothing on the line");

    m.set_mode(Mode::Execute);
    let sent_before = m.transcript.len();
    m.start_grasp();
    m.click_image(rope_pixel(&frame, 0, 0.8));
    assert!(m.wait_idle(Duration::from_secs(120)));
    assert!(m.last_error.is_none(), "{:?}", m.last_error);
    let sent: Vec<&String> = m.transcript[sent_before..].iter().collect();
    assert!(
        sent.iter().any(|l| l.contains("MOVE")),
        "the grasp went out as VAL II motions: {sent:?}"
    );
    assert!(
        sent.iter().any(|l| l.contains("CLOSEI")),
        "and closed the hand: {sent:?}"
    );
    assert!(m.held().is_some(), "the arm holds the rope");
}
