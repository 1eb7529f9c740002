//! Drawing on camera images (for `run --dry-run --overlay` and reports): the knot graph's
//! contours coloured by segment, crossings, ends, and projected tool paths.

use crate::geometry::P2;
use crate::knot::KnotGraph;
use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_rect_mut, draw_hollow_rect_mut, draw_line_segment_mut};
use imageproc::rect::Rect;

/// Segment colours, cycled.
pub const SEGMENT_COLOURS: [[u8; 3]; 6] = [
    [230, 60, 60],
    [60, 170, 230],
    [80, 200, 90],
    [240, 180, 40],
    [190, 90, 220],
    [40, 200, 190],
];
/// Tool path colours, cycled per command.
pub const PATH_COLOURS: [[u8; 3]; 4] =
    [[255, 255, 0], [0, 255, 255], [255, 0, 255], [255, 255, 255]];

pub fn polyline(img: &mut RgbImage, pts: &[P2], c: [u8; 3]) {
    for w in pts.windows(2) {
        draw_line_segment_mut(
            img,
            (w[0].x as f32, w[0].y as f32),
            (w[1].x as f32, w[1].y as f32),
            Rgb(c),
        );
    }
}

pub fn open_square(img: &mut RgbImage, at: &P2, half: i32, c: [u8; 3]) {
    let r = Rect::at(at.x as i32 - half, at.y as i32 - half)
        .of_size(2 * half as u32 + 1, 2 * half as u32 + 1);
    draw_hollow_rect_mut(img, r, Rgb(c));
}

pub fn filled_square(img: &mut RgbImage, at: &P2, half: i32, c: [u8; 3]) {
    let r = Rect::at(at.x as i32 - half, at.y as i32 - half)
        .of_size(2 * half as u32 + 1, 2 * half as u32 + 1);
    draw_filled_rect_mut(img, r, Rgb(c));
}

/// The image with the graph's pixel contours drawn (segment colours), crossings (a white square
/// over, a black one under, at the under strand) and ends (standing: open square; free: filled).
pub fn draw_graph(image: &RgbImage, g: &KnotGraph) -> RgbImage {
    let mut img = image.clone();
    for s in &g.segments {
        if let Some(px) = &s.pixels {
            polyline(
                &mut img,
                px,
                SEGMENT_COLOURS[s.index % SEGMENT_COLOURS.len()],
            );
        }
    }
    let first_px = |i: usize, last: bool| {
        g.segments
            .get(i)
            .and_then(|s| s.pixels.as_ref())
            .and_then(|p| if last { p.last() } else { p.first() })
            .copied()
    };
    for c in &g.crossings {
        if let Some(p) = first_px(c.over[1], false) {
            open_square(&mut img, &p, 5, [255, 255, 255]);
        }
    }
    if let Some(p) = first_px(0, false) {
        open_square(&mut img, &p, 6, [255, 255, 255]);
    }
    if let Some(p) = first_px(g.segments.len().saturating_sub(1), true) {
        filled_square(&mut img, &p, 4, [255, 255, 255]);
    }
    img
}
