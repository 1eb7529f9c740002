//! The camera image with everything drawn on it: the tracked contours (segments coloured and
//! numbered, crossings marked over/under, the two ends; paper Figure 4), the pointing marks
//! (paper Figure 5), and in Preview the projected motion and the ghost rope.

use super::model::{Model, Pointing};
use crate::cell::{Frame, Preview};
use crate::geometry::{P2, P3};
use egui::{
    Align2, Color32, FontId, Pos2, Rect, Sense, Shape, Stroke, StrokeKind, Vec2, pos2, vec2,
};

/// Zoom and pan of the image, kept by the app (not persisted per image).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageView {
    pub zoom: f32,
    pub pan: Vec2,
    /// Where the image was drawn last frame: screen = origin + pixel · scale.
    pub last: Option<Transform>,
}

impl Default for ImageView {
    fn default() -> Self {
        ImageView {
            zoom: 1.0,
            pan: Vec2::ZERO,
            last: None,
        }
    }
}

/// Image pixels ↔ screen points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub origin: Pos2,
    pub scale: f32,
    pub image_size: Vec2,
}

impl Transform {
    pub fn to_screen(&self, px: &P2) -> Pos2 {
        self.origin + vec2(px.x as f32, px.y as f32) * self.scale
    }
    pub fn to_image(&self, p: Pos2) -> P2 {
        let v = (p - self.origin) / self.scale;
        P2::new(v.x as f64, v.y as f64)
    }
    pub fn image_rect(&self) -> Rect {
        Rect::from_min_size(self.origin, self.image_size * self.scale)
    }
}

/// Segment colours: distinct on a dark table and under each other's labels.
const PALETTE: [Color32; 8] = [
    Color32::from_rgb(230, 25, 75),
    Color32::from_rgb(60, 180, 75),
    Color32::from_rgb(0, 130, 200),
    Color32::from_rgb(245, 130, 48),
    Color32::from_rgb(145, 30, 180),
    Color32::from_rgb(70, 240, 240),
    Color32::from_rgb(240, 50, 230),
    Color32::from_rgb(210, 245, 60),
];

pub fn segment_colour(i: usize) -> Color32 {
    PALETTE[i % PALETTE.len()]
}

const MARK: Color32 = Color32::from_rgb(255, 235, 0);
const REFERENCE: Color32 = Color32::from_rgb(0, 255, 255);
const PREVIEW: Color32 = Color32::from_rgb(255, 150, 0);

fn square(painter: &egui::Painter, c: Pos2, filled: bool, colour: Color32) {
    let r = Rect::from_center_size(c, Vec2::splat(9.0));
    if filled {
        painter.rect_filled(r, 0.0, colour);
        painter.rect_stroke(
            r,
            0.0,
            Stroke::new(1.0, Color32::BLACK),
            StrokeKind::Outside,
        );
    } else {
        painter.rect_stroke(r, 0.0, Stroke::new(2.0, colour), StrokeKind::Middle);
    }
}

/// A boxed label centred at `at`, shifted inward where it would stick out of the visible
/// area (the standing end enters at the image border, so its label would be cut in half).
fn label(painter: &egui::Painter, at: Pos2, text: &str, colour: Color32) {
    let galley = painter.layout_no_wrap(text.to_string(), FontId::proportional(13.0), colour);
    let rect = keep_inside(
        Align2::CENTER_CENTER
            .anchor_size(at, galley.size())
            .expand(2.0),
        painter.clip_rect(),
    );
    painter.rect_filled(rect, 3.0, Color32::from_black_alpha(190));
    painter.galley(rect.min + vec2(2.0, 2.0), galley, colour);
}

/// `rect` moved (not resized) to lie inside `area` where it fits; centred where it does not.
fn keep_inside(rect: egui::Rect, area: egui::Rect) -> egui::Rect {
    let shift = |lo: f32, hi: f32, min: f32, max: f32| {
        if hi - lo > max - min {
            (min + max - lo - hi) / 2.0
        } else if lo < min {
            min - lo
        } else if hi > max {
            max - hi
        } else {
            0.0
        }
    };
    rect.translate(vec2(
        shift(rect.min.x, rect.max.x, area.min.x, area.max.x),
        shift(rect.min.y, rect.max.y, area.min.y, area.max.y),
    ))
}

/// The screen points of a segment's contour.
fn segment_points(frame: &Frame, i: usize, t: &Transform) -> Vec<Pos2> {
    let seg = &frame.graph.segments[i];
    match &seg.pixels {
        Some(px) => px.iter().map(|p| t.to_screen(p)).collect(),
        None => seg
            .contour
            .points()
            .iter()
            .filter_map(|p| frame.camera.project(p))
            .map(|p| t.to_screen(&p))
            .collect(),
    }
}

fn project2(frame: &Frame, p: &P2) -> Option<P2> {
    frame.camera.project(&P3::new(p.x, p.y, 0.0))
}

/// Draws the contours of paper Figure 4.
fn draw_contours(painter: &egui::Painter, frame: &Frame, t: &Transform, labels: bool) {
    let n = frame.graph.segments.len();
    let pts: Vec<Vec<Pos2>> = (0..n).map(|i| segment_points(frame, i, t)).collect();
    for (i, p) in pts.iter().enumerate() {
        if p.len() >= 2 {
            painter.add(Shape::line(p.clone(), Stroke::new(2.5, segment_colour(i))));
        }
    }
    // Over/under: cut the under strand at the crossing, then redraw the over strand on top.
    for c in &frame.graph.crossings {
        let Some(cp) = project2(frame, &c.at) else {
            continue;
        };
        let centre = t.to_screen(&cp);
        let reach = 11.0_f32;
        painter.circle_filled(centre, 6.0, Color32::from_black_alpha(220));
        let mut over: Vec<Pos2> = Vec::new();
        if let Some(p) = pts.get(c.over[0]) {
            let mut tail: Vec<Pos2> = p
                .iter()
                .rev()
                .take_while(|q| q.distance(centre) < reach)
                .copied()
                .collect();
            tail.reverse();
            over.extend(tail);
        }
        if let Some(p) = pts.get(c.over[1]) {
            over.extend(p.iter().take_while(|q| q.distance(centre) < reach));
        }
        if over.len() >= 2 {
            painter.add(Shape::line(
                over,
                Stroke::new(3.5, segment_colour(c.over[0])),
            ));
        }
        if labels {
            let sign = if c.sign > 0 { '+' } else { '-' };
            label(
                painter,
                centre + vec2(14.0, -14.0),
                &format!("x{}{sign}", c.id),
                Color32::WHITE,
            );
        }
    }
    if labels {
        for (i, p) in pts.iter().enumerate() {
            if let Some(m) = p.get(p.len() / 2) {
                label(
                    painter,
                    *m + vec2(0.0, -12.0),
                    &i.to_string(),
                    segment_colour(i),
                );
            }
        }
    }
    // The ends: the standing end usually trails out of view, so mark where it enters.
    let image = t.image_rect();
    if let Some(first) = pts
        .first()
        .and_then(|p| p.iter().find(|q| image.contains(**q)))
    {
        painter.circle_filled(*first, 5.0, Color32::WHITE);
        label(
            painter,
            *first + vec2(0.0, 16.0),
            "standing end",
            Color32::WHITE,
        );
    }
    if let Some(last) = pts
        .last()
        .and_then(|p| p.iter().rev().find(|q| image.contains(**q)))
    {
        painter.circle_stroke(*last, 6.0, Stroke::new(2.5, Color32::WHITE));
        label(painter, *last + vec2(0.0, 16.0), "free end", Color32::WHITE);
    }
}

fn draw_marks(painter: &egui::Painter, model: &Model, t: &Transform, hover: Option<Pos2>) {
    let m = &model.marks;
    let s = |p: &P2| t.to_screen(p);
    if let (Some(d), Some(o)) = (m.destination, m.orientation) {
        painter.line_segment([s(&d), s(&o)], Stroke::new(2.0, MARK));
    }
    // While waiting for the orientation point, a rubber band to the pointer.
    if let (Pointing::MoveOrientation { destination }, Some(h)) = (model.pointing, hover) {
        painter.line_segment(
            [s(&destination), h],
            Stroke::new(1.0, MARK.gamma_multiply(0.6)),
        );
    }
    if let Some(c) = m.click {
        square(painter, s(&c), true, MARK);
    }
    if let Some(c) = m.contour {
        square(painter, s(&c), false, MARK);
    }
    if let Some(d) = m.destination {
        square(painter, s(&d), true, MARK);
    }
    if let Some(p) = m.mid {
        let c = s(&p);
        painter.line_segment(
            [c - vec2(6.0, 6.0), c + vec2(6.0, 6.0)],
            Stroke::new(2.0, MARK),
        );
        painter.line_segment(
            [c - vec2(6.0, -6.0), c + vec2(6.0, -6.0)],
            Stroke::new(2.0, MARK),
        );
    }
    if let Some(r) = m.reference {
        square(painter, s(&r), false, REFERENCE);
    }
}

/// The screen direction of a table heading (image v grows as table y falls).
fn screen_dir(heading: f64) -> Vec2 {
    vec2(heading.cos() as f32, -heading.sin() as f32)
}

fn draw_preview(painter: &egui::Painter, p: &Preview, t: &Transform) {
    let s = |q: &P2| t.to_screen(q);
    if let Some(g) = &p.ghost_rope_px
        && g.len() >= 2
    {
        painter.add(Shape::line(
            g.iter().map(s).collect(),
            Stroke::new(4.0, Color32::from_white_alpha(70)),
        ));
    }
    if p.tool_path_px.len() >= 2 {
        painter.add(Shape::dashed_line(
            &p.tool_path_px.iter().map(s).collect::<Vec<_>>(),
            Stroke::new(2.0, PREVIEW),
            6.0,
            4.0,
        ));
    }
    if let Some(a) = p.start_px {
        painter.circle_stroke(s(&a), 5.0, Stroke::new(2.0, PREVIEW));
    }
    if let Some(v) = p.via_px {
        let c = s(&v);
        let d = 6.0;
        painter.add(Shape::convex_polygon(
            vec![
                c + vec2(0.0, -d),
                c + vec2(d, 0.0),
                c + vec2(0.0, d),
                c + vec2(-d, 0.0),
            ],
            PREVIEW,
            Stroke::new(1.0, Color32::BLACK),
        ));
        label(painter, c + vec2(0.0, -16.0), "via", PREVIEW);
    }
    if let Some(g) = p.goal_px {
        let c = s(&g);
        painter.circle_filled(c, 4.0, PREVIEW);
        if let Some(phi) = p.goal_orientation {
            // The goal frame: the rope's heading (arrow) and its left normal.
            painter.arrow(c, screen_dir(phi) * 36.0, Stroke::new(2.5, PREVIEW));
            painter.line_segment(
                [c, c + screen_dir(phi + std::f64::consts::FRAC_PI_2) * 16.0],
                Stroke::new(1.5, PREVIEW),
            );
            if let Some(rot) = p.rotation
                && rot.abs() > 1e-3
            {
                // The turning sense: an arc from φ0 to φ1 with a head at φ1.
                let r = 24.0;
                let n = 24;
                let pts: Vec<Pos2> = (0..=n)
                    .map(|k| {
                        let a = phi - rot + rot * k as f64 / n as f64;
                        c + screen_dir(a) * r
                    })
                    .collect();
                let end = pts[n];
                let before = pts[n - 1];
                painter.add(Shape::line(pts, Stroke::new(1.5, REFERENCE)));
                let dir = (end - before).normalized() * 8.0;
                painter.arrow(end - dir, dir, Stroke::new(1.5, REFERENCE));
                label(
                    painter,
                    c + screen_dir(phi - rot / 2.0) * (r + 14.0),
                    &format!("{:+.0}°", rot.to_degrees()),
                    REFERENCE,
                );
            }
        }
    }
}

/// Draws the image panel and turns clicks into `Model::click_image`, drags into pan and
/// scrolling into zoom; keeps the transform in `view.last` for tests.
pub fn show(
    ui: &mut egui::Ui,
    model: &mut Model,
    view: &mut ImageView,
    texture: Option<&egui::TextureHandle>,
) {
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, Color32::from_gray(24));
    let Some(tex) = texture else {
        view.last = None;
        painter.text(
            rect.center(),
            Align2::CENTER_CENTER,
            "no image yet — connect a cell and press create",
            FontId::proportional(18.0),
            Color32::GRAY,
        );
        return;
    };
    let size = tex.size_vec2();
    // Zoom about the pointer with the scroll wheel (or pinch), pan by dragging.
    if let Some(hover) = response.hover_pos() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let factor = zoom * (scroll / 400.0).exp();
        if (factor - 1.0).abs() > 1e-4 {
            let new_zoom = (view.zoom * factor).clamp(0.2, 16.0);
            let f = new_zoom / view.zoom;
            let centre = rect.center() + view.pan;
            view.pan += (hover - centre) * (1.0 - f);
            view.zoom = new_zoom;
        }
    }
    if response.dragged() {
        view.pan += response.drag_delta();
    }
    let fit = (rect.width() / size.x)
        .min(rect.height() / size.y)
        .max(1e-3);
    let scale = fit * view.zoom;
    let origin = rect.center() + view.pan - size * scale * 0.5;
    let t = Transform {
        origin,
        scale,
        image_size: size,
    };
    view.last = Some(t);
    painter.image(
        tex.id(),
        t.image_rect(),
        Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0)),
        Color32::WHITE,
    );
    if let Some(frame) = model.frame()
        && model.settings.show_contours
    {
        draw_contours(&painter, frame, &t, model.settings.show_labels);
    }
    if let Some((_, p)) = &model.preview {
        draw_preview(&painter, p, &t);
    }
    draw_marks(&painter, model, &t, response.hover_pos());
    if response.clicked()
        && let Some(pos) = response.interact_pointer_pos()
    {
        model.click_image(t.to_image(pos));
    }
}

#[cfg(test)]
mod tests {
    use super::keep_inside;
    use egui::{Rect, pos2};

    #[test]
    fn labels_are_moved_inside_the_visible_area() {
        let area = Rect::from_min_max(pos2(0.0, 0.0), pos2(100.0, 50.0));
        let cut_left = Rect::from_min_max(pos2(-20.0, 10.0), pos2(30.0, 20.0));
        assert_eq!(
            keep_inside(cut_left, area),
            Rect::from_min_max(pos2(0.0, 10.0), pos2(50.0, 20.0))
        );
        let cut_bottom_right = Rect::from_min_max(pos2(90.0, 45.0), pos2(110.0, 55.0));
        assert_eq!(
            keep_inside(cut_bottom_right, area),
            Rect::from_min_max(pos2(80.0, 40.0), pos2(100.0, 50.0))
        );
        let inside = Rect::from_min_max(pos2(10.0, 10.0), pos2(20.0, 20.0));
        assert_eq!(keep_inside(inside, area), inside);
        let too_wide = Rect::from_min_max(pos2(-10.0, 0.0), pos2(130.0, 10.0));
        assert_eq!(keep_inside(too_wide, area).center().x, 50.0);
    }
}
