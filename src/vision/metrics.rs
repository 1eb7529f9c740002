//! Blob census on a coarse grid, and the coverage metric of the real-photo benchmark.

use super::threshold::Channel;
use crate::geometry::P2;
use image::GrayImage;

/// A connected blob of rope on the coarse grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Blob {
    /// Centroid in pixels.
    pub centre: P2,
    /// Number of grid cells.
    pub cells: usize,
    label: u32,
}

/// Connected rope blobs (8-connected) of a grid sampling every `factor`-th pixel, largest
/// first; blobs under 3 cells are noise and left out. A census, not a segmentation: it costs
/// 1/factor² of the image and is only used to say whether other things lie beside the rope.
pub struct Blobs {
    pub factor: usize,
    gw: usize,
    gh: usize,
    labels: Vec<u32>,
    pub list: Vec<Blob>,
}

impl Blobs {
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }
}

impl std::ops::Index<usize> for Blobs {
    type Output = Blob;
    fn index(&self, i: usize) -> &Blob {
        &self.list[i]
    }
}

pub fn coarse_blobs(ch: &Channel, factor: usize) -> Blobs {
    let f = factor.max(1);
    let (gw, gh) = (ch.width.div_ceil(f), ch.height.div_ceil(f));
    let mut labels = vec![0u32; gw * gh];
    let on = |gx: usize, gy: usize| ch.inside_px((gx * f) as i64, (gy * f) as i64);
    let mut list = Vec::new();
    let mut stack = Vec::new();
    let mut next = 1u32;
    for gy in 0..gh {
        for gx in 0..gw {
            if labels[gy * gw + gx] != 0 || !on(gx, gy) {
                continue;
            }
            let label = next;
            next += 1;
            labels[gy * gw + gx] = label;
            stack.push((gx, gy));
            let (mut n, mut sx, mut sy) = (0usize, 0.0, 0.0);
            while let Some((x, y)) = stack.pop() {
                n += 1;
                sx += (x * f) as f64;
                sy += (y * f) as f64;
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                        if nx < 0 || ny < 0 || nx >= gw as i64 || ny >= gh as i64 {
                            continue;
                        }
                        let (nx, ny) = (nx as usize, ny as usize);
                        if labels[ny * gw + nx] == 0 && on(nx, ny) {
                            labels[ny * gw + nx] = label;
                            stack.push((nx, ny));
                        }
                    }
                }
            }
            if n >= 3 {
                list.push(Blob {
                    centre: P2::new(sx / n as f64, sy / n as f64),
                    cells: n,
                    label,
                });
            }
        }
    }
    list.sort_by_key(|b| std::cmp::Reverse(b.cells));
    Blobs {
        factor: f,
        gw,
        gh,
        labels,
        list,
    }
}

/// Which blobs the path touches, by label.
fn touched(blobs: &Blobs, path: &[P2]) -> Vec<bool> {
    let f = blobs.factor as f64;
    // Labels run 1..=last blob's label; a flag per label (a hash set of them cost more than
    // the census itself).
    let labels = blobs.list.iter().map(|b| b.label).max().unwrap_or(0) as usize + 1;
    let mut touched = vec![false; labels];
    for p in path.iter().step_by(2) {
        let (cx, cy) = ((p.x / f).round() as i64, (p.y / f).round() as i64);
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (x, y) = (cx + dx, cy + dy);
                if x >= 0 && y >= 0 && (x as usize) < blobs.gw && (y as usize) < blobs.gh {
                    let label = blobs.labels[y as usize * blobs.gw + x as usize] as usize;
                    if label < labels {
                        touched[label] = true;
                    }
                }
            }
        }
    }
    touched
}

/// The blobs the path never touches (centres, largest first), and the area (pixels) of
/// those it does: the rope it was traced on.
pub fn split_by_path(blobs: &Blobs, path: &[P2]) -> (Vec<P2>, f64) {
    let touched = touched(blobs, path);
    let (on, off): (Vec<&Blob>, Vec<&Blob>) =
        blobs.list.iter().partition(|b| touched[b.label as usize]);
    let cells: usize = on.iter().map(|b| b.cells).sum();
    (
        off.into_iter().map(|b| b.centre).collect(),
        (cells * blobs.factor * blobs.factor) as f64,
    )
}

/// The real-photo coverage metric: the centreline drawn as a polyline of width
/// (mask area ÷ centreline length), with round joins and caps, compared with the mask by
/// DICE = 2|A∩B| / (|A| + |B|). Returns (dice, width used). Path in camera pixel
/// coordinates (pixel (x, y) covers [x, x + 1) × [y, y + 1)).
pub fn coverage_dice(mask: &GrayImage, path: &[P2]) -> (f64, f64) {
    let (w, h) = (mask.width() as usize, mask.height() as usize);
    let m = mask.as_raw();
    let area = m.iter().filter(|&&v| v > 127).count();
    let len: f64 = path.windows(2).map(|s| (s[1] - s[0]).norm()).sum();
    if len <= 0.0 || area == 0 {
        return (0.0, 0.0);
    }
    let width = area as f64 / len;
    let r = width / 2.0;
    let mut drawn = vec![false; w * h];
    for s in path.windows(2) {
        let (a, b) = (s[0], s[1]);
        let ab = b - a;
        let l2 = ab.norm_squared();
        let x0 = (a.x.min(b.x) - r - 1.0).floor().max(0.0) as usize;
        let x1 = ((a.x.max(b.x) + r).ceil() as usize).min(w.saturating_sub(1));
        let y0 = (a.y.min(b.y) - r - 1.0).floor().max(0.0) as usize;
        let y1 = ((a.y.max(b.y) + r).ceil() as usize).min(h.saturating_sub(1));
        for y in y0..=y1 {
            for x in x0..=x1 {
                let p = P2::new(x as f64 + 0.5, y as f64 + 0.5);
                let t = if l2 > 0.0 {
                    ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                if (p - (a + ab * t)).norm_squared() <= r * r {
                    drawn[y * w + x] = true;
                }
            }
        }
    }
    let (mut inter, mut nd) = (0usize, 0usize);
    for (d, &v) in drawn.iter().zip(m) {
        if *d {
            nd += 1;
            if v > 127 {
                inter += 1;
            }
        }
    }
    (2.0 * inter as f64 / (nd + area) as f64, width)
}
