//! Thresholding (paper §4.2: "an image from the overhead camera is thresholded to create a
//! binary image of rope and background").
//!
//! The rope may be any colour on any uniform background, so the channel thresholded is the
//! colour distance from the background colour, which is estimated as the per-channel median of
//! the image border (the rope covers only a small part of the border: it leaves the image
//! once). The threshold is Otsu's on that channel, from a subsampled histogram. The binary
//! image is never materialised: the tracker asks `inside` of the channel, so only pixels near
//! the rope are ever classified, and edges are located to a fraction of a pixel by bilinear
//! interpolation of the channel.

use crate::geometry::P2;
use image::RgbImage;

/// The colour-distance channel of an image, one byte per pixel.
#[derive(Clone, Debug)]
pub struct Channel {
    pub width: usize,
    pub height: usize,
    pub data: Vec<u8>,
    /// Otsu threshold on `data`: rope where the value is above it.
    pub threshold: f32,
    /// The estimated background colour.
    pub background: [u8; 3],
}

impl Channel {
    /// Builds the channel and its threshold.
    pub fn new(image: &RgbImage) -> Channel {
        let (w, h) = (image.width() as usize, image.height() as usize);
        let background = border_median(image);
        let raw = image.as_raw();
        let mut data = vec![0u8; w * h];
        let dist = Distance::new(background);
        // A coarse pass (every 4th pixel of every 4th row) gives the histogram for the
        // threshold and says where the rope may be; the full-resolution channel is then
        // computed only in 8×8 tiles near coarse pixels that are at least half-way to rope,
        // about a tenth of the image for a rope, which is most of the time saved.
        const G: usize = 4;
        const T: usize = 8;
        let (gw, gh) = (w.div_ceil(G), h.div_ceil(G));
        let mut coarse = vec![0u8; gw * gh];
        let mut hist = [0u32; 256];
        for gy in 0..gh {
            let row = &raw[3 * gy * G * w..3 * (gy * G + 1) * w];
            let out = &mut coarse[gy * gw..(gy + 1) * gw];
            dist.row::<G>(row, out);
            for &v in out.iter() {
                hist[v as usize] += 1;
            }
        }
        // Otsu alone fails when the rope is thin (1 % of the image) on a textured, noisy table:
        // the split then falls inside the background's spread. So the threshold is never below
        // a noise gate: the background median plus six times its upper quartile spread (the
        // rope covers far less than a quarter of the image).
        let gate = {
            let total: u32 = hist.iter().sum();
            let pct = |q: f64| {
                let mut acc = 0u32;
                for (v, &k) in hist.iter().enumerate() {
                    acc += k;
                    if acc as f64 >= q * total as f64 {
                        return v as f32;
                    }
                }
                255.0
            };
            let (p50, p75) = (pct(0.5), pct(0.75));
            p50 + 6.0 * (p75 - p50).max(1.0)
        };
        let threshold = (otsu(&hist) as f32 + 0.5).max(gate.min(200.0));
        let (tw, th) = (w.div_ceil(T), h.div_ceil(T));
        // The tiles holding a coarse pixel at least half-way to rope (an integer `v` is above
        // `half` exactly when it is above ⌊half⌋) …
        let half = (threshold * 0.5).floor() as u8;
        let mut hot = vec![false; tw * th];
        for gy in 0..gh {
            let hrow = &mut hot[(gy * G / T) * tw..(gy * G / T + 1) * tw];
            // A tile is T / G coarse pixels wide (gw = ⌈w / G⌉, so ⌈gw / (T / G)⌉ = tw).
            let row = &coarse[gy * gw..(gy + 1) * gw];
            for (cells, hot) in row.chunks(T / G).zip(hrow.iter_mut()) {
                *hot |= cells.iter().any(|&v| v > half);
            }
        }
        // … and their neighbours (a thin rope between samples).
        let mut active = vec![false; tw * th];
        for ty in 0..th {
            for tx in 0..tw {
                if hot[ty * tw + tx] {
                    for y in ty.saturating_sub(1)..(ty + 2).min(th) {
                        for x in tx.saturating_sub(1)..(tx + 2).min(tw) {
                            active[y * tw + x] = true;
                        }
                    }
                }
            }
        }
        // Each row of a tile row: the runs of active tiles, as one span each.
        for ty in 0..th {
            let act = &active[ty * tw..(ty + 1) * tw];
            let mut tx = 0;
            while tx < tw {
                if !act[tx] {
                    tx += 1;
                    continue;
                }
                let t0 = tx;
                while tx < tw && act[tx] {
                    tx += 1;
                }
                let (x0, x1) = (t0 * T, (tx * T).min(w));
                for y in ty * T..((ty + 1) * T).min(h) {
                    dist.row::<1>(
                        &raw[3 * (y * w + x0)..3 * (y * w + x1)],
                        &mut data[y * w + x0..y * w + x1],
                    );
                }
            }
        }
        Channel {
            width: w,
            height: h,
            data,
            threshold,
            background,
        }
    }

    /// The channel value at an integer pixel (0 outside the image: outside is background).
    #[inline]
    pub fn at(&self, x: i64, y: i64) -> f32 {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            0.0
        } else {
            self.data[y as usize * self.width + x as usize] as f32
        }
    }

    /// Bilinear value at a sub-pixel position (pixel centres at integer coordinates).
    #[inline]
    pub fn sample(&self, p: P2) -> f32 {
        let (x, y) = (
            crate::geometry::floor_i64(p.x),
            crate::geometry::floor_i64(p.y),
        );
        let (fx, fy) = (x as f64, y as f64);
        let (tx, ty) = ((p.x - fx) as f32, (p.y - fy) as f32);
        if x >= 0 && y >= 0 && x + 1 < self.width as i64 && y + 1 < self.height as i64 {
            let i = y as usize * self.width + x as usize;
            let d = &self.data;
            let a = d[i] as f32 + (d[i + 1] as f32 - d[i] as f32) * tx;
            let b = d[i + self.width] as f32
                + (d[i + self.width + 1] as f32 - d[i + self.width] as f32) * tx;
            a + (b - a) * ty
        } else {
            let a = self.at(x, y) + (self.at(x + 1, y) - self.at(x, y)) * tx;
            let b = self.at(x, y + 1) + (self.at(x + 1, y + 1) - self.at(x, y + 1)) * tx;
            a + (b - a) * ty
        }
    }

    /// Whether a sub-pixel position is rope.
    #[inline]
    pub fn inside(&self, p: P2) -> bool {
        self.sample(p) > self.threshold
    }

    /// The largest channel value that is not rope: an integer value is above the threshold
    /// exactly when it is above the threshold's floor, so `data[i] > rope_above()` is
    /// [`Channel::inside_px`] for a pixel in the image, without the conversion.
    #[inline]
    pub fn rope_above(&self) -> u8 {
        self.threshold.floor().clamp(0.0, 255.0) as u8
    }

    /// Whether an integer pixel is rope.
    #[inline]
    pub fn inside_px(&self, x: i64, y: i64) -> bool {
        self.at(x, y) > self.threshold
    }

    /// Whether a point lies inside the image rectangle (pixel centres span 0..w-1).
    pub fn contains(&self, p: P2) -> bool {
        p.x >= 0.0
            && p.y >= 0.0
            && p.x <= (self.width - 1) as f64
            && p.y <= (self.height - 1) as f64
    }
}

/// The colour difference from the background, split along the background's own colour
/// direction (a pure brightening or darkening: shadows, uneven light) and across it (a
/// different hue). Brightness changes count 0.3: a shadow on the table is not rope.
struct Distance {
    b: [f32; 3],
    u: [f32; 3],
}

/// Pixels per batch of [`Distance::row`]: the arithmetic of a batch is element-wise on
/// arrays, which the compiler turns into vector instructions (the same IEEE operations in the
/// same order as one pixel at a time, so the same values).
const LANES: usize = 8;

impl Distance {
    fn new(background: [u8; 3]) -> Distance {
        let b = background.map(|c| c as f32);
        let bn = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
        let u = if bn < 24.0 {
            [0.577_35f32; 3]
        } else {
            [b[0] / bn, b[1] / bn, b[2] / bn]
        };
        Distance { b, u }
    }

    /// The channel values of `out.len()` pixels of an RGB row, every `S`-th pixel from the
    /// row's first.
    fn row<const S: usize>(&self, rgb: &[u8], out: &mut [u8]) {
        let n = out.len();
        // Whole batches straight from the row (fixed-size chunks: no bounds checks) …
        let whole = (n / LANES).min(rgb.len() / (3 * S * LANES));
        let (head, tail) = out.split_at_mut(whole * LANES);
        for (c, o) in rgb
            .chunks_exact(3 * S * LANES)
            .zip(head.chunks_exact_mut(LANES))
        {
            let (mut r, mut g, mut b) = ([0f32; LANES], [0f32; LANES], [0f32; LANES]);
            for i in 0..LANES {
                r[i] = c[3 * S * i] as f32;
                g[i] = c[3 * S * i + 1] as f32;
                b[i] = c[3 * S * i + 2] as f32;
            }
            o.copy_from_slice(&self.batch(&r, &g, &b));
        }
        // … and the rest a pixel at a time into one more.
        for (k0, o) in tail.chunks_mut(LANES).enumerate() {
            let (mut r, mut g, mut b) = ([0f32; LANES], [0f32; LANES], [0f32; LANES]);
            for i in 0..o.len() {
                let j = 3 * S * ((whole + k0) * LANES + i);
                r[i] = rgb[j] as f32;
                g[i] = rgb[j + 1] as f32;
                b[i] = rgb[j + 2] as f32;
            }
            let v = self.batch(&r, &g, &b);
            o.copy_from_slice(&v[..o.len()]);
        }
    }

    #[inline(always)]
    fn batch(&self, r: &[f32; LANES], g: &[f32; LANES], b: &[f32; LANES]) -> [u8; LANES] {
        let (c, u) = (self.b, self.u);
        let mut out = [0u8; LANES];
        for i in 0..LANES {
            let dr = r[i] - c[0];
            let dg = g[i] - c[1];
            let db = b[i] - c[2];
            let along = dr * u[0] + dg * u[1] + db * u[2];
            let (pr, pg, pb) = (dr - along * u[0], dg - along * u[1], db - along * u[2]);
            let across = (pr * pr + pg * pg + pb * pb).sqrt();
            let v = across + 0.3 * along.abs();
            out[i] = trunc_u8(if v < 255.0 { v } else { 255.0 });
        }
        out
    }
}

/// `v as u8` for `v` in 0..=255 (never NaN), in operations that have vector forms (the
/// saturating float-to-integer conversion of `as` has none): adding 2²³ rounds to an integer
/// in the low mantissa bits, one less when that rounded up.
#[inline(always)]
fn trunc_u8(v: f32) -> u8 {
    const M: f32 = 8_388_608.0;
    let r = (v + M) - M;
    let t = if r > v { r - 1.0 } else { r };
    (t + M).to_bits() as u8
}

/// Per-channel median of the border pixels.
fn border_median(image: &RgbImage) -> [u8; 3] {
    let (w, h) = (image.width(), image.height());
    let mut hist = [[0u32; 256]; 3];
    let mut n = 0u32;
    let mut add = |x: u32, y: u32| {
        let p = image.get_pixel(x, y).0;
        for c in 0..3 {
            hist[c][p[c] as usize] += 1;
        }
        n += 1;
    };
    for x in 0..w {
        add(x, 0);
        if h > 1 {
            add(x, h - 1);
        }
    }
    for y in 1..h.saturating_sub(1) {
        add(0, y);
        if w > 1 {
            add(w - 1, y);
        }
    }
    let mut out = [0u8; 3];
    for c in 0..3 {
        let mut acc = 0;
        for (v, &k) in hist[c].iter().enumerate() {
            acc += k;
            if 2 * acc >= n {
                out[c] = v as u8;
                break;
            }
        }
    }
    out
}

/// Otsu's threshold of a histogram: the split maximising the between-class variance, reported
/// as the level halfway between the two class means. Any level between two clean modes
/// maximises the variance equally; the halfway level puts an edge where a blurred or
/// interpolated step is half-way up, so a rope's measured width does not depend on the tie.
pub fn otsu(hist: &[u32; 256]) -> u8 {
    let total: f64 = hist.iter().map(|&k| k as f64).sum();
    if total == 0.0 {
        return 128;
    }
    let sum_all: f64 = hist
        .iter()
        .enumerate()
        .map(|(i, &k)| i as f64 * k as f64)
        .sum();
    let (mut w0, mut sum0) = (0.0, 0.0);
    let (mut best, mut best_var) = (0u8, -1.0);
    for (t, &k) in hist.iter().enumerate() {
        w0 += k as f64;
        sum0 += t as f64 * k as f64;
        let w1 = total - w0;
        if w0 == 0.0 || w1 == 0.0 {
            continue;
        }
        let m0 = sum0 / w0;
        let m1 = (sum_all - sum0) / w1;
        let var = w0 * w1 * (m0 - m1) * (m0 - m1);
        if var > best_var {
            best_var = var;
            best = ((m0 + m1) / 2.0).clamp(0.0, 254.0) as u8;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trunc_u8_is_as_u8() {
        for k in 0..=25_500 {
            let v = k as f32 * 0.01;
            assert_eq!(trunc_u8(v), v as u8, "{v}");
            for w in [v.next_up(), v.next_down()] {
                if (0.0..=255.0).contains(&w) {
                    assert_eq!(trunc_u8(w), w as u8, "{w}");
                }
            }
        }
        assert_eq!(trunc_u8(-0.0), 0);
    }

    #[test]
    fn otsu_splits_two_modes() {
        let mut h = [0u32; 256];
        h[10] = 1000;
        h[200] = 30;
        let t = otsu(&h);
        assert!((10..200).contains(&t), "{t}");
    }

    #[test]
    fn channel_is_distance_from_the_border_colour() {
        let mut img = RgbImage::from_pixel(20, 10, image::Rgb([20, 30, 40]));
        // A 5×5 patch: the coarse pass samples every 4th pixel, so a rope is always seen.
        for y in 3..8 {
            for x in 8..13 {
                img.put_pixel(x, y, image::Rgb([220, 100, 140]));
            }
        }
        let c = Channel::new(&img);
        assert_eq!(c.background, [20, 30, 40]);
        assert!(c.at(10, 5) > 100.0, "{}", c.at(10, 5));
        assert!(c.inside_px(10, 5) && !c.inside_px(3, 3));
    }
}
