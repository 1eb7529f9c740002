//! Finding the rope where it leaves the image (paper §4.2: "a point on the initial segment is
//! found by searching the border of the image ... because the rope trails off the end of the
//! table and out of view").

use super::threshold::Channel;
use crate::geometry::{P2, V2};

/// A run of rope pixels along the image border.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BorderRun {
    /// Middle of the run, on the border.
    pub centre: P2,
    /// Unit normal pointing into the image at the run's centre.
    pub inward: V2,
    /// Length of the run in pixels (≥ the rope width; longer when the rope leaves obliquely).
    pub length: f64,
}

/// Every run of at least `min_len` rope pixels along the border, longest first.
pub fn border_runs(ch: &Channel, min_len: usize) -> Vec<BorderRun> {
    let (w, h) = (ch.width as i64, ch.height as i64);
    if w < 2 || h < 2 {
        return Vec::new();
    }
    // The perimeter clockwise from the top-left corner, each pixel once, with its inward normal.
    let mut ring: Vec<(i64, i64, V2)> = Vec::with_capacity(2 * (w + h) as usize);
    for x in 0..w {
        ring.push((x, 0, V2::new(0.0, 1.0)));
    }
    for y in 1..h {
        ring.push((w - 1, y, V2::new(-1.0, 0.0)));
    }
    for x in (0..w - 1).rev() {
        ring.push((x, h - 1, V2::new(0.0, -1.0)));
    }
    for y in (1..h - 1).rev() {
        ring.push((0, y, V2::new(1.0, 0.0)));
    }
    let n = ring.len();
    let mut inside: Vec<bool> = ring.iter().map(|&(x, y, _)| ch.inside_px(x, y)).collect();
    // A pixel between two rope pixels is rope: on a noisy image a thin rope's border run is
    // split by one pixel below the threshold into pieces too short to count (or, a little
    // wider, into two starts for one rope).
    let gaps: Vec<usize> = (0..n)
        .filter(|&i| !inside[i] && inside[(i + n - 1) % n] && inside[(i + 1) % n])
        .collect();
    for i in gaps {
        inside[i] = true;
    }
    let Some(first_out) = inside.iter().position(|&b| !b) else {
        // The whole border is rope: nothing sensible to start from.
        return Vec::new();
    };
    let mut runs = Vec::new();
    let mut k = 0;
    while k < n {
        let i = (first_out + k) % n;
        if !inside[i] {
            k += 1;
            continue;
        }
        let start = k;
        while k < n && inside[(first_out + k) % n] {
            k += 1;
        }
        let len = k - start;
        if len >= min_len {
            let mid = (first_out + start + len / 2) % n;
            let (x, y, normal) = ring[mid];
            // Sub-pixel centre: shift by half a pixel when the run has an even length.
            let centre = if len % 2 == 0 {
                let prev = ring[(mid + n - 1) % n];
                P2::new((x + prev.0) as f64 / 2.0, (y + prev.1) as f64 / 2.0)
            } else {
                P2::new(x as f64, y as f64)
            };
            runs.push(BorderRun {
                centre,
                inward: normal,
                length: len as f64,
            });
        }
    }
    runs.sort_by(|a, b| b.length.total_cmp(&a.length));
    runs
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{Rgb, RgbImage};

    #[test]
    fn finds_a_rope_leaving_the_left_edge() {
        let mut img = RgbImage::from_pixel(60, 40, Rgb([0, 0, 0]));
        for x in 0..30 {
            for y in 18..24 {
                img.put_pixel(x, y, Rgb([250, 120, 150]));
            }
        }
        let ch = Channel::new(&img);
        let runs = border_runs(&ch, 2);
        assert_eq!(runs.len(), 1);
        let r = runs[0];
        assert_eq!(r.length, 6.0);
        assert!(
            (r.centre.y - 20.5).abs() < 1e-9 && r.centre.x == 0.0,
            "{r:?}"
        );
        assert_eq!(r.inward, V2::new(1.0, 0.0));
    }

    #[test]
    fn a_thin_rope_split_by_one_dark_border_pixel_is_one_run() {
        // A 3 px rope leaving the bottom edge whose middle pixel on the last row is below
        // the threshold (sensor noise): one run of 3, not two of 1 (too short to count).
        let mut img = RgbImage::from_pixel(60, 40, Rgb([0, 0, 0]));
        for y in 10..40 {
            for x in 30..33 {
                img.put_pixel(x, y, Rgb([250, 120, 150]));
            }
        }
        img.put_pixel(31, 39, Rgb([20, 10, 12]));
        let ch = Channel::new(&img);
        assert!(!ch.inside_px(31, 39));
        let runs = border_runs(&ch, 2);
        assert_eq!(runs.len(), 1, "{runs:?}");
        assert_eq!(runs[0].length, 3.0);
        assert_eq!(runs[0].centre, P2::new(31.0, 39.0));
    }
}
