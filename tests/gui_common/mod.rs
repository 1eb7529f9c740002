//! A test-only work cell: the rope of paper Figure 2 (assets/ropes/figure2.json) seen by the
//! default camera, an image drawn here, and a log of every call so tests can assert that
//! Preview never executes anything.
#![allow(dead_code)]

use knotwork::camera::Camera;
use knotwork::cell::{CellError, Executed, Frame, Preview, Workcell};
use knotwork::geometry::{P2, top};
use knotwork::knot::{KnotGraph, load_rope_file};
use knotwork::lang::parametric::Command;
use knotwork::motion::{Bound, Held, bind};
use std::sync::{Arc, Mutex};

pub mod window;

pub type Log = Arc<Mutex<Vec<String>>>;

pub fn figure2_frame() -> Frame {
    figure2_frame_with(Camera::default())
}

/// The Figure 2 rope seen by `camera`.
pub fn figure2_frame_with(camera: Camera) -> Frame {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/ropes/figure2.json");
    let rope = load_rope_file(std::path::Path::new(path)).expect("figure2 rope");
    let mut graph = KnotGraph::from_centerline(&rope.centerline).expect("graph");
    graph.attach_pixels(|p| camera.project(p));
    let mut image =
        image::RgbImage::from_pixel(camera.width, camera.height, image::Rgb([40, 60, 40]));
    // The rope: a 9-pixel-wide light band along the projected centreline.
    let pts = graph.centerline.points().to_vec();
    for w in pts.windows(2) {
        let (Some(a), Some(b)) = (camera.project(&w[0]), camera.project(&w[1])) else {
            continue;
        };
        let n = ((b - a).norm().ceil() as usize).max(1);
        for k in 0..=n {
            let c = a + (b - a) * (k as f64 / n as f64);
            for dy in -4i32..=4 {
                for dx in -4i32..=4 {
                    if dx * dx + dy * dy > 16 {
                        continue;
                    }
                    let (x, y) = (c.x as i32 + dx, c.y as i32 + dy);
                    if x >= 0 && y >= 0 && (x as u32) < camera.width && (y as u32) < camera.height {
                        image.put_pixel(x as u32, y as u32, image::Rgb([225, 215, 190]));
                    }
                }
            }
        }
    }
    Frame {
        image,
        camera,
        graph,
        vision_ms: 1.0,
        warnings: Vec::new(),
    }
}

/// The pixel of the rope point at `proportion` along segment `segment`.
pub fn rope_pixel(frame: &Frame, segment: usize, proportion: f64) -> P2 {
    let s = &frame.graph.segments[segment];
    let p = frame
        .graph
        .centerline
        .at_arc_length(s.start_arc_length + proportion * s.length())
        .point;
    frame.camera.project(&p).expect("in view")
}

/// Table point → pixel.
pub fn table_to_px(frame: &Frame, p: &P2) -> P2 {
    frame
        .camera
        .project(&knotwork::geometry::P3::new(p.x, p.y, 0.0))
        .expect("in view")
}

pub struct TestCell {
    pub log: Log,
    camera: Camera,
    frame: Option<Frame>,
    held: Option<Held>,
    preview_held: Option<Held>,
    transcript: Vec<String>,
}

impl TestCell {
    /// A cell that has already taken its first image.
    pub fn new(log: Log) -> TestCell {
        TestCell::with_camera(log, Camera::default())
    }

    pub fn with_camera(log: Log, camera: Camera) -> TestCell {
        TestCell {
            log,
            frame: Some(figure2_frame_with(camera.clone())),
            camera,
            held: None,
            preview_held: None,
            transcript: Vec::new(),
        }
    }
}

impl Workcell for TestCell {
    fn describe(&self) -> String {
        "test cell (figure 2 rope)".into()
    }
    fn execute(&mut self, command: &Command) -> Result<Executed, CellError> {
        self.log.lock().unwrap().push(format!("execute {command}"));
        self.transcript.push(format!("> {command}"));
        if *command == Command::Create {
            let f = figure2_frame_with(self.camera.clone());
            self.frame = Some(f.clone());
            return Ok(Executed {
                bound: None,
                transcript: vec![],
                frame: Some(f),
            });
        }
        let graph = &self
            .frame
            .as_ref()
            .ok_or(CellError("no frame".into()))?
            .graph;
        let b = bind(command, graph, self.held.as_ref()).map_err(|e| CellError(e.to_string()))?;
        self.held = b.held_after(self.held);
        self.preview_held = self.held;
        Ok(Executed {
            bound: Some(b),
            transcript: vec![format!("> {command}")],
            frame: None,
        })
    }
    fn preview(&mut self, command: &Command) -> Result<Preview, CellError> {
        self.log.lock().unwrap().push(format!("preview {command}"));
        let frame = self.frame.as_ref().ok_or(CellError("no frame".into()))?;
        let b = bind(command, &frame.graph, self.preview_held.as_ref())
            .map_err(|e| CellError(e.to_string()))?;
        // Nothing moves in a preview, but a previewed grasp holds for the next preview, so a
        // grasp-move sequence can be previewed end to end.
        self.preview_held = b.held_after(self.preview_held);
        let px = |p: &P2| table_to_px(frame, p);
        Ok(match b {
            Bound::Move(m) => Preview {
                tool_path_px: vec![px(&m.start), px(&m.via), px(&m.destination)],
                start_px: Some(px(&m.start)),
                via_px: Some(px(&m.via)),
                goal_px: Some(px(&m.destination)),
                goal_orientation: Some(m.goal_orientation),
                rotation: Some(m.rotation),
                ghost_rope_px: None,
                steps: vec!["lift".into(), "move".into(), "lower".into()],
            },
            Bound::Grasp(r) => Preview {
                start_px: Some(px(&top(&r.point))),
                steps: vec!["approach".into(), "grasp".into()],
                ..Preview::default()
            },
            _ => Preview::default(),
        })
    }
    fn where_is(&mut self) -> Result<String, CellError> {
        self.log.lock().unwrap().push("where".into());
        Ok("X 0 Y 0 Z 500".into())
    }
    fn frame(&self) -> Option<&Frame> {
        self.frame.as_ref()
    }
    fn held(&self) -> Option<Held> {
        self.held
    }
    fn transcript(&self) -> Vec<String> {
        self.transcript.clone()
    }
}

pub fn connector(log: Log) -> knotwork::gui::Connector {
    Box::new(move || Ok(Box::new(TestCell::new(log)) as Box<dyn Workcell>))
}

pub fn connector_with(log: Log, camera: Camera) -> knotwork::gui::Connector {
    Box::new(move || Ok(Box::new(TestCell::with_camera(log, camera)) as Box<dyn Workcell>))
}
