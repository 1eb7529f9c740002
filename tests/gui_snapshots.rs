//! Snapshot tests of the workbench's main views, rendered by wgpu (egui_kittest) and compared
//! with the PNGs in tests/snapshots/. They need a Vulkan driver (lavapipe from Debian's
//! mesa-vulkan-drivers is enough, no GPU): where none is installed they skip with a notice, and
//! fail when `CI` is set (`.ci/run` installs lavapipe first). `UPDATE_SNAPSHOTS=1 cargo test
//! --test gui_snapshots` rewrites them after a deliberate change of the looks; look at the new
//! PNGs before committing them.

mod gui_common;

use egui_kittest::SnapshotOptions;
use gui_common::window::{click_image, grasp_and_move, press, rendered_harness};
use gui_common::{Log, figure2_frame, rope_pixel};
use knotwork::gui::Mode;

/// Anti-aliased edges may differ by a few levels between Vulkan drivers; anything larger than
/// a stray pixel here and there is a real change.
fn options() -> SnapshotOptions {
    SnapshotOptions::new().threshold(2.0).max_failed_pixels(200)
}

/// Whether a Vulkan driver is installed: the loader finds drivers by their manifests in these
/// folders, or by the files that `VK_ICD_FILENAMES` / `VK_DRIVER_FILES` name. Without one,
/// wgpu finds no adapter and the harness cannot render.
fn vulkan_driver_installed() -> bool {
    let named = ["VK_ICD_FILENAMES", "VK_DRIVER_FILES"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|f| !f.is_empty()));
    let dirs = [
        "/usr/share/vulkan/icd.d",
        "/usr/local/share/vulkan/icd.d",
        "/etc/vulkan/icd.d",
    ];
    named
        || dirs.iter().any(|d| {
            std::fs::read_dir(d).is_ok_and(|entries| {
                entries
                    .flatten()
                    .any(|e| e.path().extension().is_some_and(|x| x == "json"))
            })
        })
}

/// True when the snapshot can be rendered; otherwise prints why it is skipped (and fails
/// under CI, which must render them).
fn can_render() -> bool {
    if vulkan_driver_installed() {
        return true;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI is set but no Vulkan driver is installed: apt-get install mesa-vulkan-drivers"
    );
    eprintln!(
        "notice: no Vulkan driver installed; snapshot test skipped \
         (apt-get install mesa-vulkan-drivers to run it)"
    );
    false
}

#[test]
fn the_connected_workbench_shows_the_traced_rope() {
    if !can_render() {
        return;
    }
    let log = Log::default();
    let mut h = rendered_harness(Mode::Execute, &log);
    h.snapshot_options("workbench_connected", &options());
}

#[test]
fn a_grasp_marks_the_click_and_the_contour_point() {
    if !can_render() {
        return;
    }
    let log = Log::default();
    let mut h = rendered_harness(Mode::Execute, &log);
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
    if !can_render() {
        return;
    }
    let log = Log::default();
    let mut h = rendered_harness(Mode::Preview, &log);
    grasp_and_move(&mut h, "counterclockwise");
    assert!(h.state().model.preview.is_some());
    h.snapshot_options("workbench_preview_move", &options());
}
