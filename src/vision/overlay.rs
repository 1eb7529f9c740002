//! The overlay of paper Figure 4: each segment's contour in its own colour and numbered,
//! crossings marked over/under, the standing end (square) and free end (ring) marked.
//! Labels use a built-in 3×5 bitmap font, so no font file is needed.

use super::{Calibration, Traced};
use crate::geometry::P2;
use image::{Rgb, RgbImage};

const PALETTE: [[u8; 3]; 8] = [
    [0, 200, 255],
    [255, 220, 0],
    [80, 255, 80],
    [255, 80, 255],
    [255, 140, 0],
    [0, 255, 200],
    [160, 120, 255],
    [255, 255, 255],
];

/// 3×5 glyphs, rows top to bottom, 3 bits each (MSB left).
fn glyph(c: char) -> Option<[u8; 5]> {
    Some(match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        'O' => [7, 5, 5, 5, 7],
        'U' => [5, 5, 5, 5, 7],
        '+' => [0, 2, 7, 2, 0],
        '-' => [0, 0, 7, 0, 0],
        'S' => [7, 4, 7, 1, 7],
        'F' => [7, 4, 6, 4, 4],
        _ => return None,
    })
}

fn put(img: &mut RgbImage, x: i64, y: i64, c: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, Rgb(c));
    }
}

fn disc(img: &mut RgbImage, p: P2, r: f64, c: [u8; 3]) {
    let ri = r.ceil() as i64;
    // Camera pixel coordinates: pixel x covers [x, x + 1).
    let (cx, cy) = (p.x.floor() as i64, p.y.floor() as i64);
    for dy in -ri..=ri {
        for dx in -ri..=ri {
            if ((dx * dx + dy * dy) as f64) <= r * r {
                put(img, cx + dx, cy + dy, c);
            }
        }
    }
}

fn line(img: &mut RgbImage, a: P2, b: P2, r: f64, c: [u8; 3]) {
    let n = (b - a).norm().ceil().max(1.0) as usize;
    for i in 0..=n {
        disc(img, a + (b - a) * (i as f64 / n as f64), r, c);
    }
}

/// Draws `text` with its top-left at (x, y), each font pixel `scale` pixels, on a dark box.
pub fn text(img: &mut RgbImage, x: i64, y: i64, s: &str, scale: i64, c: [u8; 3]) {
    let n = s.chars().count() as i64;
    for yy in y - 1..y + 5 * scale + 1 {
        for xx in x - 1..x + n * 4 * scale {
            put(img, xx, yy, [0, 0, 0]);
        }
    }
    for (k, ch) in s.chars().enumerate() {
        let Some(g) = glyph(ch) else { continue };
        for (row, bits) in g.iter().enumerate() {
            for col in 0..3 {
                if bits & (4 >> col) != 0 {
                    for sy in 0..scale {
                        for sx in 0..scale {
                            put(
                                img,
                                x + (k as i64 * 4 + col) * scale + sx,
                                y + row as i64 * scale + sy,
                                c,
                            );
                        }
                    }
                }
            }
        }
    }
}

/// The overlay image of a trace.
pub fn draw(image: &RgbImage, traced: &Traced, calib: &Calibration) -> RgbImage {
    let mut img = image.clone();
    let scale = if image.width() >= 600 { 2 } else { 1 };
    for s in &traced.graph.segments {
        let c = PALETTE[s.index % PALETTE.len()];
        let px = s.pixels.as_deref().unwrap_or(&[]);
        for w in px.windows(2) {
            line(&mut img, w[0], w[1], 1.0, c);
        }
        if !px.is_empty() {
            let m = px[px.len() / 2];
            text(
                &mut img,
                m.x as i64 + 6,
                m.y as i64 - 6,
                &s.index.to_string(),
                scale,
                c,
            );
        }
    }
    let pp = &traced.pixel_path;
    let w = traced.width_px.max(4.0);
    for c in &traced.graph.crossings {
        let p = calib.to_pixel(c.at);
        let seg_dir = |arc: f64| {
            let g = &traced.graph;
            let a = g.centerline.at_arc_length(arc - 1e-3).point;
            let b = g.centerline.at_arc_length(arc + 1e-3).point;
            let (pa, pb) = (
                calib.to_pixel(P2::new(a.x, a.y)),
                calib.to_pixel(P2::new(b.x, b.y)),
            );
            let d = pb - pa;
            if d.norm() > 1e-9 { d / d.norm() } else { d }
        };
        let (od, ud) = (seg_dir(c.over_arc_length), seg_dir(c.under_arc_length));
        // Under: two short black dashes beyond the over strand; over: an unbroken white bar.
        for sgn in [-1.0, 1.0] {
            line(
                &mut img,
                p + ud * (sgn * 0.7 * w),
                p + ud * (sgn * 1.2 * w),
                1.5,
                [0, 0, 0],
            );
        }
        line(&mut img, p - od * w, p + od * w, 1.5, [255, 255, 255]);
        disc(&mut img, p, 3.0, [255, 0, 0]);
        let label = format!("{}{}", c.id, if c.sign > 0 { '+' } else { '-' });
        text(
            &mut img,
            p.x as i64 + 8,
            p.y as i64 + 8,
            &label,
            scale,
            [255, 80, 80],
        );
    }
    if let (Some(&a), Some(&b)) = (pp.first(), pp.last()) {
        for dy in -5i64..=5 {
            for dx in -5i64..=5 {
                if dx.abs() == 5 || dy.abs() == 5 {
                    put(&mut img, a.x as i64 + dx, a.y as i64 + dy, [0, 255, 0]);
                }
            }
        }
        text(
            &mut img,
            a.x as i64 + 8,
            a.y as i64 - 14,
            "S",
            scale,
            [0, 255, 0],
        );
        for k in 0..64 {
            let t = k as f64 / 64.0 * std::f64::consts::TAU;
            disc(
                &mut img,
                b + crate::geometry::V2::new(t.cos(), t.sin()) * 6.0,
                0.6,
                [255, 0, 0],
            );
        }
        text(
            &mut img,
            b.x as i64 + 8,
            b.y as i64 - 14,
            "F",
            scale,
            [255, 0, 0],
        );
    }
    img
}
