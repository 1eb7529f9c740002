//! The workbench on the test cell of `tests/gui_common` (the Figure 2 rope, a drawn image and
//! a logging cell that moves nothing): for screenshots and trying the pointing tool before a
//! real cell is wired in. Not shipped: `knotwork gui` never connects a stand-in.
//!
//! `cargo run --example gui_demo -- [--screenshot OUT.png] [--preview-move]`

#[path = "../tests/gui_common/mod.rs"]
mod gui_common;

use knotwork::gui::{Connectors, GuiOptions};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let screenshot = args
        .iter()
        .position(|a| a == "--screenshot")
        .and_then(|i| args.get(i + 1))
        .map(std::path::PathBuf::from);
    let log = gui_common::Log::default();
    let program = args
        .iter()
        .position(|a| a == "--program")
        .and_then(|i| args.get(i + 1))
        .map(std::path::PathBuf::from);
    let r = knotwork::gui::run(GuiOptions {
        initial: Some(gui_common::connector(log)),
        connectors: Connectors::default(),
        image: None,
        program,
        session: None,
        screenshot,
        setup: args.iter().any(|a| a == "--preview-move").then(|| {
            Box::new(|m: &mut knotwork::gui::Model| {
                use knotwork::geometry::P2;
                let Some(f) = m.frame().cloned() else { return };
                m.set_mode(knotwork::gui::Mode::Preview);
                m.start_grasp();
                m.click_image(
                    gui_common::rope_pixel(&f, 0, 0.95) + knotwork::geometry::V2::new(3.0, 5.0),
                );
                m.start_move();
                m.click_image(P2::new(300.0, 300.0));
                m.click_image(P2::new(300.0, 260.0));
                m.click_image(P2::new(420.0, 200.0));
                m.choose_direction(knotwork::lang::parametric::Direction::Counterclockwise);
                m.wait_idle(std::time::Duration::from_secs(5));
            }) as knotwork::gui::view::Setup
        }),
    });
    if let Err(e) = r {
        eprintln!("{e}");
        std::process::exit(2);
    }
}
