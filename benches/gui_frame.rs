//! The cost of one workbench frame on the CPU: a 1280×960 camera image with every overlay
//! (contours, labels, crossings, the pointing marks and a previewed move), laid out by egui
//! and tessellated, headless (no GPU). Budget: 4 ms.

#[path = "../tests/gui_common/mod.rs"]
mod gui_common;

use criterion::{Criterion, criterion_group, criterion_main};
use knotwork::camera::Camera;
use knotwork::geometry::P2;
use knotwork::gui::Mode;
use knotwork::lang::parametric::Direction;
use std::time::Duration;

fn input() -> egui::RawInput {
    egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(1360.0, 860.0),
        )),
        ..Default::default()
    }
}

fn bench(c: &mut Criterion) {
    let ctx = egui::Context::default();
    let log = gui_common::Log::default();
    let camera = Camera::overhead(1280, 960, 0.9);
    let mut app = gui_common::window::app(
        &ctx,
        Mode::Preview,
        gui_common::connector_with(log, camera.clone()),
    );
    assert!(app.model.wait_idle(Duration::from_secs(10)));
    let f = app.model.frame().cloned().expect("frame");
    app.model.start_grasp();
    app.model.click_image(gui_common::rope_pixel(&f, 0, 0.95));
    app.model.start_move();
    app.model.click_image(P2::new(600.0, 600.0));
    app.model.click_image(P2::new(600.0, 520.0));
    app.model.click_image(P2::new(840.0, 400.0));
    app.model.choose_direction(Direction::Counterclockwise);
    assert!(app.model.wait_idle(Duration::from_secs(10)));
    assert!(app.model.preview.is_some(), "a previewed move is drawn");
    // First frame uploads the texture; measure the steady state.
    let _ = ctx.run_ui(input(), |ui| app.draw(ui));
    c.bench_function("gui_frame_1280x960_all_overlays", |b| {
        b.iter(|| {
            let out = ctx.run_ui(input(), |ui| app.draw(ui));
            let prims = ctx.tessellate(out.shapes, out.pixels_per_point);
            std::hint::black_box(prims.len())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
