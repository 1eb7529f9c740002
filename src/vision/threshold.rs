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

/// The first pass over an image: the background colour, the colour distance at every `G`-th
/// pixel of every `G`-th row, and the threshold from their histogram. It is enough to tell how
/// wide the rope is ([`Coarse::width_estimate`]) before the full channel is computed, so the
/// channel can be computed binned when the rope is wide.
#[derive(Clone, Debug)]
pub struct Coarse {
    width: usize,
    height: usize,
    background: [u8; 3],
    dist: Distance,
    /// Coarse samples, `gw` a row.
    samples: Vec<u8>,
    gw: usize,
    gh: usize,
    threshold: f32,
    /// Whether colours are averaged over 3×3 pixels before their distance is taken: on an
    /// image whose noise is a third of the rope's contrast or more (see [`Coarse::new`]).
    denoise: bool,
    /// [`Coarse::width_estimate`], measured once.
    width_px: Option<f64>,
}

/// The coarse pass samples every `G`-th pixel of every `G`-th row.
const G: usize = 4;
/// The full channel is computed in `T`×`T` tiles (of channel pixels).
const T: usize = 8;

impl Coarse {
    pub fn new(image: &RgbImage) -> Coarse {
        let (w, h) = (image.width() as usize, image.height() as usize);
        let background = border_median(image);
        let dist = Distance::new(background);
        let (gw, gh) = (w.div_ceil(G), h.div_ceil(G));
        let (mut samples, (mut threshold, p50, split)) = Self::pass(image, &dist, gw, gh, false);
        // A noisy image (sensor noise, a textured table) whose typical background distance is
        // a third of the split between rope and table or more breaks a thin rope into pieces at
        // any threshold. Averaging 3×3 pixels first cuts the noise threefold while a rope 3 px
        // or wider keeps its contrast at its middle, and the split is taken again.
        let denoise = 3.0 * p50 >= split;
        if denoise {
            (samples, (threshold, _, _)) = Self::pass(image, &dist, gw, gh, true);
        }
        let mut coarse = Coarse {
            width: w,
            height: h,
            background,
            dist,
            samples,
            gw,
            gh,
            threshold,
            denoise,
            width_px: None,
        };
        coarse.width_px = coarse.measure_width();
        coarse
    }

    /// The coarse samples (colours averaged 3×3 when `denoise`), and from their histogram the
    /// threshold, the median background distance and Otsu's split.
    fn pass(
        image: &RgbImage,
        dist: &Distance,
        gw: usize,
        gh: usize,
        denoise: bool,
    ) -> (Vec<u8>, (f32, f32, f32)) {
        let w = image.width() as usize;
        let raw = image.as_raw();
        let mut samples = vec![0u8; gw * gh];
        let mut hist = [0u32; 256];
        let mut mean = Vec::new();
        for gy in 0..gh {
            let out = &mut samples[gy * gw..(gy + 1) * gw];
            if denoise {
                mean3x3_row(image, gy * G, 0, w, G, &mut mean);
                dist.row::<1>(&mean, out);
            } else {
                dist.row::<G>(&raw[3 * gy * G * w..3 * (gy * G + 1) * w], out);
            }
            for &v in out.iter() {
                hist[v as usize] += 1;
            }
        }
        (samples, threshold_of(&hist))
    }

    /// Samples of the coarse grid shifted by half a step both ways (at `G·i + G/2`, `G·j +
    /// G/2`; 0 past the image), for where the rope may be only: a rope under `G` px wide can
    /// run between the grid's rows or columns for its whole length (a straight stretch from
    /// the border, say) and show in no sample of it, but not between both grids' (their
    /// union is a square lattice `G/√2` apart, turned 45°).
    fn shifted_pass(
        image: &RgbImage,
        dist: &Distance,
        gw: usize,
        gh: usize,
        denoise: bool,
    ) -> Vec<u8> {
        let (w, h) = (image.width() as usize, image.height() as usize);
        let raw = image.as_raw();
        let mut out = vec![0u8; gw * gh];
        let x0 = G / 2;
        if w <= x0 {
            return out;
        }
        let n = (w - x0).div_ceil(G).min(gw);
        let mut mean = Vec::new();
        for gy in 0..gh {
            let y = gy * G + G / 2;
            if y >= h {
                break;
            }
            let o = &mut out[gy * gw..gy * gw + n];
            if denoise {
                mean3x3_row(image, y, x0, w, G, &mut mean);
                dist.row::<1>(&mean, o);
            } else {
                dist.row::<G>(&raw[3 * (y * w + x0)..3 * (y + 1) * w], o);
            }
        }
        out
    }

    /// The rope's width in pixels from the coarse samples alone, or `None` when they show no
    /// rope: area over half the perimeter, the width of a long strip. The area is the count
    /// of rope samples times `G²`. The perimeter is Cauchy–Crofton's: a curve of length `L`
    /// meets lines `s` apart at angle θ `N_θ ≈ L·E|sin(φ − θ)| / s` times, so
    /// `L ≈ (π/2)·mean_θ(s_θ·N_θ)`, with `N_θ` how often neighbouring samples change between
    /// rope and background along rows and columns (`s = G`) and both diagonals (`s = G/√2`).
    /// Four directions keep the error within ±4 % whichever way the rope runs (rows and
    /// columns alone: −21 % to +11 %). So `w ≈ 2A/P = 16·G·count / (π·changes)`, diagonal
    /// changes counted `1/√2`. Rope ends and noise specks pull it down a little; it only has
    /// to tell a rope of 5 px from one of 10.
    pub fn width_estimate(&self) -> Option<f64> {
        self.width_px
    }

    fn measure_width(&self) -> Option<f64> {
        let above = self.threshold.floor().clamp(0.0, 255.0) as u8;
        // Rows of 0/1 rope flags, this one and the one above: sums of flags and of XORs of
        // neighbours, which vectorise.
        let gw = self.gw;
        let (mut up, mut row) = (vec![0u8; gw], vec![0u8; gw]);
        let (mut count, mut straight, mut diagonal) = (0usize, 0usize, 0usize);
        let changes =
            |a: &[u8], b: &[u8]| a.iter().zip(b).map(|(a, b)| (a ^ b) as u32).sum::<u32>() as usize;
        for gy in 0..self.gh {
            let samples = &self.samples[gy * gw..(gy + 1) * gw];
            for (f, &v) in row.iter_mut().zip(samples) {
                *f = (v > above) as u8;
            }
            count += row.iter().map(|&f| f as u32).sum::<u32>() as usize;
            straight += changes(&row, &row[1..]);
            if gy > 0 {
                straight += changes(&row, &up);
                diagonal += changes(&row, &up[1..]) + changes(&row[1..], &up);
            }
            std::mem::swap(&mut up, &mut row);
        }
        let changes = straight as f64 + diagonal as f64 * std::f64::consts::FRAC_1_SQRT_2;
        (changes > 0.0).then(|| 16.0 * G as f64 * count as f64 / (std::f64::consts::PI * changes))
    }
}

impl Channel {
    /// Builds the channel and its threshold.
    pub fn new(image: &RgbImage) -> Channel {
        Channel::binned(image, Coarse::new(image), 1)
    }

    /// The channel of `image` with `bin`×`bin` pixels averaged into one (`bin` is 1, 2 or 3;
    /// the last rows and columns are dropped when the size is not a multiple): channel pixel `(x, y)` is the
    /// colour distance of the mean colour of image pixels `bin·x .. bin·x + bin` (likewise
    /// in `y`), so its centre is at image pixel `bin·x + (bin − 1)/2`; at bin 1 on a noisy
    /// image (`coarse` chose to denoise), of the mean colour of the 3×3 pixels about it.
    /// `coarse` must be this image's.
    pub fn binned(image: &RgbImage, coarse: Coarse, bin: usize) -> Channel {
        let bin = bin.clamp(1, 3);
        let (w, h) = (coarse.width / bin, coarse.height / bin);
        let raw = image.as_raw();
        let iw = coarse.width;
        let mut data = vec![0u8; w * h];
        let (gw, gh, dist) = (coarse.gw, coarse.gh, &coarse.dist);
        let threshold = coarse.threshold;
        // The coarse pass says where the rope may be; the full-resolution channel is computed
        // only in tiles near coarse samples that are at least half-way to rope, about a tenth
        // of the image for a rope, which is most of the time saved.
        let (tw, th) = (w.div_ceil(T), h.div_ceil(T));
        // The shifted grid is needed only for a rope under `G` px wide, and is sampled for one
        // the coarse samples estimate under `2·G` (a wider one always covers whole rows and
        // columns of the grid): 3–11 % more instructions a trace on a rope that needs none.
        let shifted = if bin == 1 && coarse.width_estimate().is_none_or(|w| w < 2.0 * G as f64) {
            Coarse::shifted_pass(image, dist, gw, gh, coarse.denoise)
        } else {
            Vec::new()
        };
        // The tiles holding a coarse sample at least half-way to rope (an integer `v` is above
        // `half` exactly when it is above ⌊half⌋) …
        let half = (threshold * 0.5).floor() as u8;
        let mut hot = vec![false; tw * th];
        // A tile is `T·bin / G` coarse samples wide and high.
        let per_tile = T * bin / G;
        for gy in 0..gh {
            let ty = gy / per_tile;
            if ty >= th {
                break;
            }
            let hrow = &mut hot[ty * tw..(ty + 1) * tw];
            let row = &coarse.samples[gy * gw..(gy + 1) * gw];
            for (cells, hot) in row.chunks(per_tile).zip(hrow.iter_mut()) {
                *hot |= cells.iter().any(|&v| v > half);
            }
            if let Some(row) = shifted.get(gy * gw..(gy + 1) * gw) {
                for (cells, hot) in row.chunks(per_tile).zip(hrow.iter_mut()) {
                    *hot |= cells.iter().any(|&v| v > half);
                }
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
        let mut sums: Vec<u16> = Vec::new();
        let mut mean: Vec<u8> = Vec::new();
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
                    let out = &mut data[y * w + x0..y * w + x1];
                    let span = |k: usize| {
                        let r = (bin * y + k) * iw;
                        &raw[3 * (r + bin * x0)..3 * (r + bin * x1)]
                    };
                    match bin {
                        1 if coarse.denoise => {
                            mean3x3_row(image, y, x0, x1, 1, &mut mean);
                            dist.row::<1>(&mean, out);
                        }
                        1 => dist.row::<1>(span(0), out),
                        2 => dist.row_binned::<2>([span(0), span(1)], &mut sums, out),
                        _ => dist.row_binned::<3>([span(0), span(1), span(2)], &mut sums, out),
                    }
                }
            }
        }
        Channel {
            width: w,
            height: h,
            data,
            threshold,
            background: coarse.background,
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
    /// Always inlined: the tracker's edge searches call it in their inner loops.
    #[inline(always)]
    pub fn sample(&self, p: P2) -> f32 {
        let (x, y) = (
            crate::geometry::floor_i64(p.x),
            crate::geometry::floor_i64(p.y),
        );
        let (fx, fy) = (x as f64, y as f64);
        let (tx, ty) = ((p.x - fx) as f32, (p.y - fy) as f32);
        if x >= 0 && y >= 0 && x + 1 < self.width as i64 && y + 1 < self.height as i64 {
            let i = y as usize * self.width + x as usize;
            let (top, bottom) = (&self.data[i..i + 2], &self.data[i + self.width..][..2]);
            let a = top[0] as f32 + (top[1] as f32 - top[0] as f32) * tx;
            let b = bottom[0] as f32 + (bottom[1] as f32 - bottom[0] as f32) * tx;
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

    /// Whether a point lies at least `inset` inside the image rectangle of pixel centres.
    pub fn contains_inset(&self, p: P2, inset: f64) -> bool {
        p.x >= inset
            && p.y >= inset
            && p.x <= (self.width - 1) as f64 - inset
            && p.y <= (self.height - 1) as f64 - inset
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
#[derive(Clone, Debug)]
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

    /// The channel values of `out.len()` pixels binned `K`×`K`: `rows` are the `K` RGB rows
    /// (`K` pixels for each output), and each output is the distance of the `K²` pixels'
    /// mean colour.
    fn row_binned<const K: usize>(&self, rows: [&[u8]; K], sums: &mut Vec<u16>, out: &mut [u8]) {
        let n = rows.iter().fold(out.len(), |n, r| n.min(r.len() / (3 * K)));
        // The rows added first, element by element (contiguous: vector adds), …
        sums.clear();
        sums.extend(rows[0][..3 * K * n].iter().map(|&a| a as u16));
        for row in &rows[1..] {
            for (s, &a) in sums.iter_mut().zip(&row[..3 * K * n]) {
                *s += a as u16;
            }
        }
        // … then each output's `K` columns of each channel.
        let scale = 1.0 / (K * K) as f32;
        let mean = |s: &[u16], k: usize| {
            let mut t = 0u16;
            for c in 0..K {
                t += s[k + 3 * c];
            }
            t as f32 * scale
        };
        let whole = n / LANES;
        let (head, tail) = out[..n].split_at_mut(whole * LANES);
        for (s, o) in sums
            .chunks_exact(3 * K * LANES)
            .zip(head.chunks_exact_mut(LANES))
        {
            let (mut r, mut g, mut b) = ([0f32; LANES], [0f32; LANES], [0f32; LANES]);
            for i in 0..LANES {
                r[i] = mean(s, 3 * K * i);
                g[i] = mean(s, 3 * K * i + 1);
                b[i] = mean(s, 3 * K * i + 2);
            }
            o.copy_from_slice(&self.batch(&r, &g, &b));
        }
        let base = 3 * K * whole * LANES;
        for (k0, o) in tail.chunks_mut(LANES).enumerate() {
            let (mut r, mut g, mut b) = ([0f32; LANES], [0f32; LANES], [0f32; LANES]);
            for i in 0..o.len() {
                let k = base + 3 * K * (k0 * LANES + i);
                r[i] = mean(sums, k);
                g[i] = mean(sums, k + 1);
                b[i] = mean(sums, k + 2);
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

/// The threshold of a coarse histogram, with its median and Otsu's split (the last value of
/// the lower class).
///
/// Otsu alone fails when the rope is thin (1 % of the image) on a textured, noisy table: the
/// split then falls inside the background's spread. So the threshold is never below a noise
/// gate: the background median plus six times its upper quartile spread (the rope covers far
/// less than a quarter of the image).
fn threshold_of(hist: &[u32; 256]) -> (f32, f32, f32) {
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
    let gate = p50 + 6.0 * (p75 - p50).max(1.0);
    let split = otsu(hist) as f32;
    ((split + 0.5).max(gate.min(200.0)), p50, split)
}

/// The mean colours of the 3×3 pixels about `(x, y)` for `x` in `x0..x1` by `step` (clamped to
/// the image), as an RGB row in `out`.
fn mean3x3_row(image: &RgbImage, y: usize, x0: usize, x1: usize, step: usize, out: &mut Vec<u8>) {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let raw = image.as_raw();
    let rows = [y.saturating_sub(1), y, (y + 1).min(h - 1)];
    out.clear();
    for x in (x0..x1).step_by(step) {
        let cols = [x.saturating_sub(1), x, (x + 1).min(w - 1)];
        let mut sum = [0u32; 3];
        for &ry in &rows {
            for &cx in &cols {
                let i = 3 * (ry * w + cx);
                for c in 0..3 {
                    sum[c] += raw[i + c] as u32;
                }
            }
        }
        out.extend(sum.map(|v| ((v + 4) / 9) as u8));
    }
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

    /// A 4 px rope of low contrast on a table with strong sensor noise: (the noisy image, the
    /// rope's midline at every column, as pixel rows).
    fn noisy_thin_rope(noise: i32) -> (RgbImage, Vec<f64>) {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (w, h) = (320u32, 240u32);
        let mid: Vec<f64> = (0..w)
            .map(|x| 120.0 + 30.0 * (x as f64 / 40.0).sin())
            .collect();
        let img = RgbImage::from_fn(w, h, |x, y| {
            let rope = (y as f64 - mid[x as usize]).abs() < 2.0;
            let base: [i32; 3] = if rope { [150, 62, 56] } else { [112, 86, 62] };
            image::Rgb(base.map(|c| (c + rng.random_range(-noise..=noise)).clamp(0, 255) as u8))
        });
        (img, mid)
    }

    /// Fractions of the midline's pixels that are not rope, and of the pixels 8 px to either
    /// side that are.
    fn broken_and_false(ch: &Channel, mid: &[f64]) -> (f64, f64) {
        let (mut broken, mut false_rope, mut n) = (0, 0, 0);
        for (x, &y) in mid.iter().enumerate().skip(4).take(mid.len() - 8) {
            let (x, y) = (x as i64, y.round() as i64);
            n += 1;
            broken += !ch.inside_px(x, y) as usize;
            false_rope += ch.inside_px(x, y - 8) as usize + ch.inside_px(x, y + 8) as usize;
        }
        (broken as f64 / n as f64, false_rope as f64 / (2 * n) as f64)
    }

    #[test]
    fn a_thin_rope_in_strong_noise_is_seen_whole_on_colours_averaged_3x3() {
        let (img, mid) = noisy_thin_rope(35);
        let coarse = Coarse::new(&img);
        assert!(coarse.denoise, "threshold {}", coarse.threshold);
        let (broken, false_rope) =
            broken_and_false(&Channel::binned(&img, coarse.clone(), 1), &mid);
        // Without the averaging (samples and threshold as before it) the same image breaks
        // the rope into pieces.
        let (samples, (threshold, _, _)) =
            Coarse::pass(&img, &coarse.dist, coarse.gw, coarse.gh, false);
        let raw = Coarse {
            denoise: false,
            samples,
            threshold,
            ..coarse
        };
        let (raw_broken, _) = broken_and_false(&Channel::binned(&img, raw, 1), &mid);
        assert!(broken < 0.01 && false_rope < 0.01, "{broken} {false_rope}");
        assert!(raw_broken > 0.05, "{raw_broken}");
        // A clean image of the same rope is not averaged.
        let (clean, _) = noisy_thin_rope(4);
        assert!(!Coarse::new(&clean).denoise);
    }

    #[test]
    fn a_3px_rope_between_the_coarse_grid_columns_is_in_the_channel() {
        // A straight 3 px rope from the top edge down columns 9–11, between the coarse
        // samples at 8 and 12 on every sampled row, joined at the bottom to a stretch the
        // grid does see (a rope leaving the image straight, bending further in).
        let mut img = RgbImage::from_pixel(64, 48, image::Rgb([110, 90, 70]));
        let rope = image::Rgb([230, 220, 190]);
        for y in 0..33 {
            for x in 9..12 {
                img.put_pixel(x, y, rope);
            }
        }
        for y in 30..33 {
            for x in 9..50 {
                img.put_pixel(x, y, rope);
            }
        }
        let c = Channel::new(&img);
        for y in [0, 5, 15, 25] {
            assert!(c.inside_px(10, y), "({}, {y}) at {}", 10, c.at(10, y));
        }
        let runs = super::super::border::border_runs(&c, 2);
        assert_eq!(runs.len(), 1, "{runs:?}");
        assert_eq!(runs[0].centre, P2::new(10.0, 0.0));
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

    /// A dark table with a bright rope: two loops, circles of radius 150 and 90 px, `width`
    /// px across (pixels whose centre is within `width / 2` of the circles).
    fn rope_image(width: f64, w: u32, h: u32) -> RgbImage {
        let mut img = RgbImage::from_pixel(w, h, image::Rgb([30, 28, 25]));
        let (cx, cy) = (w as f64 * 0.4, h as f64 * 0.5);
        for y in 0..h {
            for x in 0..w {
                let r = |ox: f64, oy: f64| (x as f64 - ox).hypot(y as f64 - oy);
                if (r(cx, cy) - 150.0).abs() <= width / 2.0
                    || (r(cx + 270.0, cy) - 90.0).abs() <= width / 2.0
                {
                    img.put_pixel(x, y, image::Rgb([230, 120, 150]));
                }
            }
        }
        img
    }

    #[test]
    fn coarse_width_estimate_is_the_rope_width() {
        // Curved rope, from 4 px (the coarse samples are 4 px apart) to 24 px: within 8 %
        // (measured: +7 % at 4 and 5 px, within 6 % from 6 px up).
        // (A short straight piece aliases with the sample grid: a 6 px line along a row is
        // seen on one or two rows of samples, and its estimate is 4.2 px.)
        for width in [4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 12.0, 15.0, 18.0, 24.0] {
            let est = Coarse::new(&rope_image(width, 800, 600))
                .width_estimate()
                .expect("rope seen");
            assert!(
                (est - width).abs() <= 0.08 * width,
                "width {width}: estimated {est:.2}"
            );
        }
        let empty = RgbImage::from_pixel(64, 48, image::Rgb([30, 28, 25]));
        assert_eq!(Coarse::new(&empty).width_estimate(), None);
    }

    #[test]
    fn binned_channel_is_the_distance_of_the_mean_colour() {
        // Odd sizes drop the last rows and columns; a binned pixel straddling the rope's edge
        // has the distance of the mean colour of the pixels it bins.
        let img = rope_image(12.0, 641, 481);
        let full = Channel::new(&img);
        for bin in [2usize, 3] {
            let c = Channel::binned(&img, Coarse::new(&img), bin);
            assert_eq!((c.width, c.height), (641 / bin, 481 / bin));
            assert_eq!(c.threshold, full.threshold);
            let dist = Distance::new(full.background);
            // (100, 240) straddles the ring's outer edge for both bins.
            for (y, x) in [(240usize, 100usize), (235, 60), (100, 90), (20, 20)] {
                let (bx, by) = (x / bin, y / bin);
                let mut sum = [0u32; 3];
                for yy in by * bin..(by + 1) * bin {
                    for xx in bx * bin..(bx + 1) * bin {
                        let p = img.get_pixel(xx as u32, yy as u32).0;
                        for k in 0..3 {
                            sum[k] += p[k] as u32;
                        }
                    }
                }
                let n = (bin * bin) as f32;
                let mean = sum.map(|v| [v as f32 / n; LANES]);
                let want = dist.batch(&mean[0], &mean[1], &mean[2])[0];
                let got = c.data[by * c.width + bx];
                assert_eq!(got, want, "bin {bin} at image ({x}, {y})");
            }
        }
    }
}
