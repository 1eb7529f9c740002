//! Snapshot tests of the workbench's main views, rendered by wgpu (egui_kittest) and compared
//! with the PNGs in tests/snapshots/. They need a Vulkan adapter (lavapipe from Debian's
//! mesa-vulkan-drivers is enough), so they run only with `--features snapshots`, which
//! `.ci/run` turns on after installing it. `UPDATE_SNAPSHOTS=1 cargo test --features snapshots
//! --test gui_snapshots` rewrites them after a deliberate change of the looks; look at the
//! new PNGs before committing them.
#![cfg(feature = "snapshots")]

mod gui_common;

use egui_kittest::SnapshotOptions;
use gui_common::window::{click_image, grasp_and_move, harness, press};
use gui_common::{Log, figure2_frame, rope_pixel};
use knotwork::gui::Mode;

/// Anti-aliased edges may differ by a few levels between Vulkan drivers; anything larger than
/// a stray pixel here and there is a real change.
fn options() -> SnapshotOptions {
    SnapshotOptions::new().threshold(2.0).max_failed_pixels(200)
}

#[test]
fn the_connected_workbench_shows_the_traced_rope() {
    let log = Log::default();
    let mut h = harness(Mode::Execute, &log);
    h.snapshot_options("workbench_connected", &options());
}

#[test]
fn a_grasp_marks_the_click_and_the_contour_point() {
    let log = Log::default();
    let mut h = harness(Mode::Execute, &log);
    let f = figure2_frame();
    press(&mut h, "grasp");
    click_image(
        &mut h,
        rope_pixel(&f, 0, 0.95) + knotwork::geometry::V2::new(3.0, 5.0),
    );
    h.snapshot_options("workbench_grasp", &options());
}

#[test]
fn a_previewed_move_draws_path_via_point_and_goal_frame() {
    let log = Log::default();
    let mut h = harness(Mode::Preview, &log);
    grasp_and_move(&mut h, "counterclockwise");
    assert!(h.state().model.preview.is_some());
    h.snapshot_options("workbench_preview_move", &options());
}
