//! The overhead camera's renderer: RGB images of the table and rope plus an aligned depth image.
//!
//! Capsules are rasterised with a z-buffer: each segment covers a pixel box; for every pixel in
//! it the viewing ray is met with the capsule (the ray is nearly vertical, so the tube's top
//! surface is found at the pixel's table point, refined once at the surface height) and the
//! nearest surface wins. Shading then runs once per pixel:
//! - the rope as a tube (Lambert + a soft highlight) with a braid pattern along it;
//! - a cast shadow from a light map (the rope projected along the light direction onto the
//!   table plane, storing blocker heights), which is what darkens the under-strand at a
//!   crossing and the table beside the rope, plus a screen-space occlusion term near higher rope;
//! - a textured table (wood-like grain and blotches, fixed to the table, cached per renderer);
//! - optionally a lighting gradient with vignetting, then sensor noise and a slight blur.
//!
//! A vision system tuned on [`RenderOptions::clean`] images should be tried on
//! [`RenderOptions::harsh`] ones, as on real photographs.

use super::World;
use crate::camera::Camera;
use crate::geometry::{P2, P3};
use image::{ImageBuffer, Luma, RgbImage};

/// What the image should look like.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Sensor noise: standard deviation in 8-bit levels.
    pub noise_sigma: f64,
    /// Lighting gradient strength, 0 (even) to about 0.6 (one side much darker), with
    /// vignetting in proportion.
    pub lighting_gradient: f64,
    /// Direction of the gradient's bright side in the image (rad, counterclockwise from +u).
    pub gradient_angle: f64,
    /// Wood-like texture on the table (else a flat colour).
    pub table_texture: bool,
    /// Cast shadows and occlusion darkening.
    pub shadows: bool,
    /// A slight optical blur (3×3 binomial).
    pub blur: bool,
    /// Draw the gripper's fingers when they are in view.
    pub draw_gripper: bool,
    /// Table base colour (sRGB).
    pub table_colour: [u8; 3],
    /// Direction toward the light (table frame; normalised when used).
    pub light: [f64; 3],
    /// Seed of the sensor noise and table texture.
    pub seed: u64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            noise_sigma: 3.0,
            lighting_gradient: 0.0,
            gradient_angle: 0.6,
            table_texture: true,
            shadows: true,
            blur: true,
            draw_gripper: true,
            table_colour: [118, 92, 66],
            light: [-0.35, 0.45, 0.82],
            seed: 1,
        }
    }
}

impl RenderOptions {
    /// No noise, no gradient, plain table: the easy case.
    pub fn clean() -> Self {
        RenderOptions {
            noise_sigma: 0.0,
            lighting_gradient: 0.0,
            table_texture: false,
            blur: false,
            ..RenderOptions::default()
        }
    }

    /// Strong noise and an uneven light: what a tuned-on-clean vision system should fail on.
    pub fn harsh() -> Self {
        RenderOptions {
            noise_sigma: 9.0,
            lighting_gradient: 0.5,
            ..RenderOptions::default()
        }
    }
}

/// A rendered frame: RGB plus depth along the optical axis (m), row-major, aligned pixel for
/// pixel.
#[derive(Clone, Debug)]
pub struct Frame {
    pub rgb: RgbImage,
    pub depth: Vec<f32>,
}

impl Frame {
    pub fn width(&self) -> u32 {
        self.rgb.width()
    }

    pub fn height(&self) -> u32 {
        self.rgb.height()
    }

    /// Depth at a pixel (m), `None` outside the image.
    pub fn depth_at(&self, u: u32, v: u32) -> Option<f32> {
        (u < self.width() && v < self.height()).then(|| self.depth[(v * self.width() + u) as usize])
    }

    /// The depth image as 16-bit millimetres (0 = no data; saturates at 65.535 m).
    pub fn depth_mm(&self) -> ImageBuffer<Luma<u16>, Vec<u16>> {
        let data = self
            .depth
            .iter()
            .map(|d| (d * 1000.0).round().clamp(0.0, 65535.0) as u16)
            .collect();
        ImageBuffer::from_raw(self.width(), self.height(), data)
            .unwrap_or_else(|| ImageBuffer::new(self.width(), self.height()))
    }

    pub fn save_rgb(&self, path: &std::path::Path) -> Result<(), image::ImageError> {
        self.rgb.save(path)
    }

    /// Saves the depth as a 16-bit PNG in millimetres.
    pub fn save_depth_png(&self, path: &std::path::Path) -> Result<(), image::ImageError> {
        self.depth_mm()
            .save_with_format(path, image::ImageFormat::Png)
    }
}

/// A tube to draw: a centreline, its diameter and colour.
#[derive(Clone, Copy, Debug)]
pub struct Tube<'a> {
    pub centerline: &'a [P3],
    pub diameter: f64,
    pub colour: [u8; 3],
}

/// The renderer: a camera, options, and what does not change from frame to frame: the table
/// texture (linear RGB per pixel) and the sensor noise (8-bit levels per pixel and channel;
/// the noise is a fixed pattern of the renderer's seed, as it always was).
#[derive(Clone, Debug)]
pub struct Renderer {
    pub camera: Camera,
    pub options: RenderOptions,
    /// Shared by clones (fixed once made).
    cache: std::sync::Arc<Cache>,
}

/// What a renderer computes once.
#[derive(Debug)]
struct Cache {
    table: Vec<[f32; 3]>,
    noise: Vec<[f32; 3]>,
    /// The bare table as the camera sees it: sRGB before blur and noise, and the finished
    /// 8-bit image. A frame starts from these and redraws only the tiles near the rope.
    bg_srgb: Vec<[f32; 3]>,
    bg: Vec<u8>,
}

/// The lighting gradient with vignetting at pixel (u, v) (1 when there is none).
#[inline]
fn gradient_factor(o: &RenderOptions, w: usize, h: usize, u: usize, v: usize) -> f32 {
    if o.lighting_gradient <= 0.0 {
        return 1.0;
    }
    let g = o.lighting_gradient as f32;
    let (gx, gy) = (
        o.gradient_angle.cos() as f32,
        -o.gradient_angle.sin() as f32,
    );
    let diag = (((w * w + h * h) as f64).sqrt() / 2.0) as f32;
    let du = (u as f32 - w as f32 / 2.0) / diag;
    let dv = (v as f32 - h as f32 / 2.0) / diag;
    let along = du * gx + dv * gy;
    let r2 = du * du + dv * dv;
    ((1.0 + g * along) * (1.0 - 0.5 * g * r2)).max(0.05)
}

/// The 3×3 binomial blur at (u, v) of the image `at(x, y)` gives, edges clamped.
#[inline]
fn blur3(
    w: usize,
    h: usize,
    u: usize,
    v: usize,
    at: impl Fn(usize, usize) -> [f32; 3],
) -> [f32; 3] {
    let (u0, u2) = (u.saturating_sub(1), (u + 1).min(w - 1));
    let (v0, v2) = (v.saturating_sub(1), (v + 1).min(h - 1));
    let mix = |a: [f32; 3], b: [f32; 3], c: [f32; 3]| {
        [
            0.25 * a[0] + 0.5 * b[0] + 0.25 * c[0],
            0.25 * a[1] + 0.5 * b[1] + 0.25 * c[1],
            0.25 * a[2] + 0.5 * b[2] + 0.25 * c[2],
        ]
    };
    let row = |y: usize| mix(at(u0, y), at(u, y), at(u2, y));
    mix(row(v0), row(v), row(v2))
}

/// The 3×3 binomial blur of `img` at (u, v), edges clamped.
#[inline]
fn blur_at(img: &[[f32; 3]], w: usize, h: usize, u: usize, v: usize) -> [f32; 3] {
    blur3(w, h, u, v, |x, y| img[y * w + x])
}

/// [`blur_at`] for a pixel of a busy tile: its neighbours come from `img` where their tile is
/// busy and from the bare table `bg` elsewhere.
#[inline]
fn blur_busy(
    img: &[[f32; 3]],
    bg: &[[f32; 3]],
    zb: &ZBuffer,
    w: usize,
    h: usize,
    u: usize,
    v: usize,
) -> [f32; 3] {
    blur3(w, h, u, v, |x, y| {
        let i = y * w + x;
        if zb.busy[(y / TILE) * zb.tw + x / TILE] {
            img[i]
        } else {
            bg[i]
        }
    })
}

/// Sensor noise added and rounded to 8 bits (round half up of the clamped value, the same as
/// rounding first).
#[inline]
fn quantise(c: [f32; 3], n: [f32; 3]) -> [u8; 3] {
    let q = |k: usize| ((c[k] + n[k]).clamp(0.0, 255.0) + 0.5) as u8;
    [q(0), q(1), q(2)]
}

const KIND_TABLE: u8 = 0;
const KIND_ROPE: u8 = 1;
const KIND_GRIPPER: u8 = 2;

/// Tile size (px) of the "near rope or shadow" mask: elsewhere a pixel is plain table.
const TILE: usize = 8;

/// Per-pixel result of rasterisation.
#[derive(Clone, Copy)]
struct Frag {
    z: f32,
    kind: u8,
    seg: u32,
    n: [f32; 3],
    /// Arc length (m) and angle around the tube (rad), for the braid.
    s: f32,
    phi: f32,
}

const TABLE_FRAG: Frag = Frag {
    z: 0.0,
    kind: KIND_TABLE,
    seg: 0,
    n: [0.0, 0.0, 1.0],
    s: 0.0,
    phi: 0.0,
};

/// The z-buffer: the height of the nearest surface at each pixel (0 = table), and for pixels
/// covered by rope or gripper the index + 1 of its fragment (0 = table). Fragments are only
/// kept for covered pixels, so clearing costs two small arrays, not a fragment per pixel.
struct ZBuffer {
    z: Vec<f32>,
    id: Vec<u32>,
    frags: Vec<Frag>,
    /// Tiles within `margin` pixels of anything drawn or any shadow (see [`TILE`]).
    busy: Vec<bool>,
    /// How far beyond what is drawn the image can change (px): the occlusion probe's reach
    /// and the blur's pixel, so every pixel outside the busy tiles is bare table and so is
    /// every pixel next to one.
    margin: i64,
    tw: usize,
    th: usize,
}

impl ZBuffer {
    fn new(w: usize, h: usize, margin: i64) -> ZBuffer {
        let (tw, th) = (w.div_ceil(TILE), h.div_ceil(TILE));
        ZBuffer {
            z: vec![0.0; w * h],
            id: vec![0; w * h],
            frags: Vec::new(),
            busy: vec![false; tw * th],
            margin,
            tw,
            th,
        }
    }

    #[inline]
    fn frag(&self, i: usize) -> Frag {
        match self.id[i] {
            0 => TABLE_FRAG,
            k => self.frags[k as usize - 1],
        }
    }

    #[inline]
    fn put(&mut self, i: usize, f: Frag) {
        self.z[i] = f.z;
        match self.id[i] {
            0 => {
                self.frags.push(f);
                self.id[i] = self.frags.len() as u32;
            }
            k => self.frags[k as usize - 1] = f,
        }
    }

    /// Marks busy the tiles that a pixel box (inclusive) widened by the margin touches.
    fn mark(&mut self, u0: i64, u1: i64, v0: i64, v1: i64) {
        let (t, m) = (TILE as i64, self.margin);
        let x0 = (u0 - m).div_euclid(t).max(0);
        let x1 = (u1 + m).div_euclid(t).min(self.tw as i64 - 1);
        let y0 = (v0 - m).div_euclid(t).max(0);
        let y1 = (v1 + m).div_euclid(t).min(self.th as i64 - 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                self.busy[y as usize * self.tw + x as usize] = true;
            }
        }
    }
}

fn srgb_to_linear(c: u8) -> f32 {
    (c as f32 / 255.0).powf(2.2)
}

/// Entries of the linear → sRGB table, indexed by the square root of the linear value over
/// [0, `SRGB_SQRT_MAX`]; linear interpolation between entries is within 0.01 levels.
const SRGB_LUT_N: usize = 2048;
const SRGB_SQRT_MAX: f32 = 2.0;

fn srgb_lut() -> &'static [f32] {
    static LUT: std::sync::OnceLock<Vec<f32>> = std::sync::OnceLock::new();
    LUT.get_or_init(|| {
        (0..=SRGB_LUT_N + 1)
            .map(|k| {
                let s = k as f32 / SRGB_LUT_N as f32 * SRGB_SQRT_MAX;
                (s * s).powf(1.0 / 2.2) * 255.0
            })
            .collect()
    })
}

/// `c^(1/2.2)·255` for a linear value, by table (exact formula beyond the table's range).
#[inline]
fn linear_to_srgb_lut(lut: &[f32], c: f32) -> f32 {
    let c = c.max(0.0);
    let x = c.sqrt() * (SRGB_LUT_N as f32 / SRGB_SQRT_MAX);
    if x >= SRGB_LUT_N as f32 {
        return c.powf(1.0 / 2.2) * 255.0;
    }
    let k = x as usize;
    let f = x - k as f32;
    lut[k] + (lut[k + 1] - lut[k]) * f
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn hash01(ix: i64, iy: i64, seed: u64) -> f32 {
    let h = splitmix(
        seed ^ (ix as u64).wrapping_mul(0x1656_67B1)
            ^ (iy as u64).wrapping_mul(0x27D4_EB2F_1656_67C5),
    );
    (h >> 40) as f32 / (1u64 << 24) as f32
}

/// Smooth value noise in [0, 1].
#[cfg(test)]
fn value_noise(x: f64, y: f64, seed: u64) -> f32 {
    let (fx, fy) = (x.floor(), y.floor());
    let (ix, iy) = (fx as i64, fy as i64);
    let (tx, ty) = ((x - fx) as f32, (y - fy) as f32);
    let sx = tx * tx * (3.0 - 2.0 * tx);
    let sy = ty * ty * (3.0 - 2.0 * ty);
    let a = hash01(ix, iy, seed);
    let b = hash01(ix + 1, iy, seed);
    let c = hash01(ix, iy + 1, seed);
    let d = hash01(ix + 1, iy + 1, seed);
    let top = a + (b - a) * sx;
    let bottom = c + (d - c) * sx;
    top + (bottom - top) * sy
}

/// Value noise with its lattice hashes computed once over a known range: the same values as
/// `value_noise`, a table lookup instead of four hashes per call.
struct Lattice {
    ix0: i64,
    iy0: i64,
    nx: i64,
    ny: i64,
    seed: u64,
    vals: Vec<f32>,
}

impl Lattice {
    fn new(x: (f64, f64), y: (f64, f64), seed: u64) -> Lattice {
        let (ix0, iy0) = (x.0.floor() as i64 - 1, y.0.floor() as i64 - 1);
        let (nx, ny) = (x.1.floor() as i64 - ix0 + 3, y.1.floor() as i64 - iy0 + 3);
        let mut vals = Vec::with_capacity((nx * ny) as usize);
        for j in 0..ny {
            for i in 0..nx {
                vals.push(hash01(ix0 + i, iy0 + j, seed));
            }
        }
        Lattice {
            ix0,
            iy0,
            nx,
            ny,
            seed,
            vals,
        }
    }

    #[inline]
    fn at(&self, ix: i64, iy: i64) -> f32 {
        let (i, j) = (ix - self.ix0, iy - self.iy0);
        if i >= 0 && j >= 0 && i < self.nx && j < self.ny {
            self.vals[(j * self.nx + i) as usize]
        } else {
            hash01(ix, iy, self.seed)
        }
    }

    #[inline]
    fn noise(&self, x: f64, y: f64) -> f32 {
        let (fx, fy) = (x.floor(), y.floor());
        let (ix, iy) = (fx as i64, fy as i64);
        let (tx, ty) = ((x - fx) as f32, (y - fy) as f32);
        let sx = tx * tx * (3.0 - 2.0 * tx);
        let sy = ty * ty * (3.0 - 2.0 * ty);
        let a = self.at(ix, iy);
        let b = self.at(ix + 1, iy);
        let c = self.at(ix, iy + 1);
        let d = self.at(ix + 1, iy + 1);
        let top = a + (b - a) * sx;
        let bottom = c + (d - c) * sx;
        top + (bottom - top) * sy
    }
}

/// An approximately normal deviate from a hash (sum of four uniforms, variance 1).
fn gauss(h: u64) -> f32 {
    let u = |k: u32| ((h >> (k * 16)) & 0xFFFF) as f32 / 65535.0;
    (u(0) + u(1) + u(2) + u(3) - 2.0) * 1.732_050_8
}

impl Renderer {
    pub fn new(camera: Camera, options: RenderOptions) -> Renderer {
        let (w, h) = (camera.width as usize, camera.height as usize);
        let base = options.table_colour.map(srgb_to_linear);
        let mut table = Vec::with_capacity(w * h);
        // The table points seen at the pixel centres span this range.
        let c0 = camera.unproject(&P2::new(0.5, 0.5), 0.0);
        let c1 = camera.unproject(&P2::new(w as f64 - 0.5, h as f64 - 0.5), 0.0);
        let xr = (c0.x.min(c1.x), c0.x.max(c1.x));
        let yr = (c0.y.min(c1.y), c0.y.max(c1.y));
        let tex = options
            .table_texture
            .then(|| TableTexture::new(xr, yr, options.seed));
        for v in 0..h {
            for u in 0..w {
                let p = camera.unproject(&P2::new(u as f64 + 0.5, v as f64 + 0.5), 0.0);
                let f = match &tex {
                    Some(t) => t.at(p.x, p.y),
                    None => 1.0,
                };
                table.push([base[0] * f, base[1] * f, base[2] * f.powf(1.1)]);
            }
        }
        let sigma = options.noise_sigma as f32;
        let noise = if sigma > 0.0 {
            let s = options.seed.wrapping_mul(31);
            (0..w * h)
                .map(|i| [0, 1, 2].map(|ch| sigma * gauss(splitmix(s ^ ((i * 3 + ch) as u64)))))
                .collect()
        } else {
            Vec::new()
        };
        let lut = srgb_lut();
        let mut bg_srgb = Vec::with_capacity(w * h);
        for v in 0..h {
            for u in 0..w {
                let f = gradient_factor(&options, w, h, u, v);
                bg_srgb.push(table[v * w + u].map(|x| linear_to_srgb_lut(lut, x * f)));
            }
        }
        let mut bg = vec![0u8; w * h * 3];
        for v in 0..h {
            for u in 0..w {
                let i = v * w + u;
                let c = if options.blur {
                    blur_at(&bg_srgb, w, h, u, v)
                } else {
                    bg_srgb[i]
                };
                let n = noise.get(i).copied().unwrap_or([0.0; 3]);
                bg[3 * i..3 * i + 3].copy_from_slice(&quantise(c, n));
            }
        }
        Renderer {
            camera,
            options,
            cache: std::sync::Arc::new(Cache {
                table,
                noise,
                bg_srgb,
                bg,
            }),
        }
    }

    /// Renders the world: its rope, and the gripper's fingers when in view.
    pub fn render(&self, world: &World) -> Frame {
        let centerline = world.centerline();
        let tube = Tube {
            centerline: &centerline,
            diameter: world.diameter(),
            colour: world.rope.spec.colour,
        };
        let gripper = self.options.draw_gripper.then_some(&world.gripper);
        self.render_tubes(&[tube], gripper)
    }

    /// Renders a rope given by its centreline.
    pub fn render_rope(&self, centerline: &[P3], diameter: f64, colour: [u8; 3]) -> Frame {
        self.render_tubes(
            &[Tube {
                centerline,
                diameter,
                colour,
            }],
            None,
        )
    }

    fn render_tubes(&self, tubes: &[Tube<'_>], gripper: Option<&super::Gripper>) -> Frame {
        let cam = &self.camera;
        let (w, h) = (cam.width as usize, cam.height as usize);
        let px_per_m = cam.fx / cam.position[2];
        // Occlusion probes reach `rad` pixels (below); the blur one more, and one for luck.
        let rad = (0.008 * px_per_m).max(2.0);
        let mut zb = ZBuffer::new(w, h, rad.ceil() as i64 + 2);
        let mut colours: Vec<[f32; 3]> = Vec::with_capacity(tubes.len());
        let mut seg_base = 0u32;
        let mut bases = Vec::with_capacity(tubes.len());
        for t in tubes {
            colours.push(t.colour.map(srgb_to_linear));
            bases.push(seg_base);
            self.raster_tube(t, seg_base, (colours.len() - 1) as u8, &mut zb);
            seg_base += t.centerline.len() as u32 + 8;
        }
        if let Some(g) = gripper {
            self.raster_gripper(g, &mut zb);
        }
        // Light map: blockers' heights along the light direction, in image coordinates of
        // the table plane.
        let light = nalgebra::Vector3::from(self.options.light).normalize();
        let shadow_map = self
            .options
            .shadows
            .then(|| self.light_map(tubes, &bases, &light, &mut zb));
        let half = nalgebra::Vector3::new(light.x, light.y, light.z + 1.0).normalize();
        let (lx, ly, lz) = (light.x as f32, light.y as f32, light.z as f32);
        let (hx, hy, hz) = (half.x as f32, half.y as f32, half.z as f32);
        // Occlusion probe offsets (8 directions at a fixed radius).
        let probes: [(isize, isize); 8] = std::array::from_fn(|k| {
            let a = k as f64 * std::f64::consts::FRAC_PI_4;
            (
                (rad * a.cos()).floor() as isize,
                (rad * a.sin()).floor() as isize,
            )
        });
        let lut = srgb_lut();
        let table_shade_den = 0.3 + 0.7 * lz;
        // Only the busy tiles differ from the bare table: shade them over its sRGB image.
        // Zeroed memory is mapped lazily, so only the pages of busy tiles are ever touched.
        let mut srgb = vec![[0f32; 3]; w * h];
        let tiles: Vec<(usize, usize)> = (0..zb.th)
            .flat_map(|ty| (0..zb.tw).map(move |tx| (tx, ty)))
            .filter(|&(tx, ty)| zb.busy[ty * zb.tw + tx])
            .collect();
        let pixels = |&(tx, ty): &(usize, usize)| {
            (ty * TILE..((ty + 1) * TILE).min(h))
                .flat_map(move |v| (tx * TILE..((tx + 1) * TILE).min(w)).map(move |u| (u, v)))
        };
        for (u, v) in tiles.iter().flat_map(pixels) {
            let i = v * w + u;
            {
                let c = {
                    let f = zb.frag(i);
                    let mut lit = 1.0f32;
                    if let Some(map) = shadow_map.as_ref() {
                        let pix = P2::new(u as f64 + 0.5, v as f64 + 0.5);
                        let p = cam.unproject(&pix, f.z as f64);
                        // Shadow: anything of the rope above along the light ray?
                        let q = P3::new(
                            p.x - p.z * light.x / light.z,
                            p.y - p.z * light.y / light.z,
                            0.0,
                        );
                        if let Some(qp) = cam.project(&q) {
                            let mut blocked = 0.0;
                            for (du, dv) in
                                [(0.0, 0.0), (1.5, 0.0), (-1.5, 0.0), (0.0, 1.5), (0.0, -1.5)]
                            {
                                let (su, sv) = (qp.x + du, qp.y + dv);
                                if su >= 0.0 && sv >= 0.0 && (su as usize) < w && (sv as usize) < h
                                {
                                    let (bz, bseg) = map[sv as usize * w + su as usize];
                                    let own = f.kind == KIND_ROPE
                                        && (bseg as i64 - f.seg as i64).abs() <= 3;
                                    if bz > f.z + 0.0015 && !own {
                                        blocked += 0.2;
                                    }
                                }
                            }
                            lit = 1.0 - 0.6 * blocked;
                        }
                        // Occlusion: higher surfaces nearby darken (the band beside an
                        // over-strand).
                        let mut occ = 0.0f32;
                        for &(ou, ov) in &probes {
                            let su = u as isize + ou;
                            let sv = v as isize + ov;
                            if su >= 0 && sv >= 0 && (su as usize) < w && (sv as usize) < h {
                                let dz = zb.z[sv as usize * w + su as usize] - f.z;
                                occ += (dz / 0.01).clamp(0.0, 1.0);
                            }
                        }
                        lit *= 1.0 - 0.45 * (occ / 8.0).min(1.0);
                    }
                    match f.kind {
                        KIND_ROPE => {
                            let base = colours[(f.seg >> 24) as usize];
                            let [nx, ny, nz] = f.n;
                            let diff = (nx * lx + ny * ly + nz * lz).max(0.0);
                            let spec = (nx * hx + ny * hy + nz * hz).max(0.0).powi(24) * 0.18;
                            let pitch = 0.009f32;
                            let a = std::f32::consts::TAU * f.s / pitch;
                            let braid = 0.88
                                + 0.06 * (a + 3.0 * f.phi).sin()
                                + 0.06 * (a - 3.0 * f.phi + 1.3).sin();
                            let shade = 0.28 + 0.72 * diff * lit;
                            base.map(|b| b * braid * shade + spec * lit)
                        }
                        KIND_GRIPPER => {
                            let shade = 0.35 + 0.65 * (f.n[2] * lz).max(0.0) * lit;
                            [0.05 * shade, 0.05 * shade, 0.06 * shade]
                        }
                        _ => {
                            let t = self.cache.table[i];
                            let shade = 0.3 + 0.7 * lz * lit;
                            t.map(|c| c * shade / table_shade_den)
                        }
                    }
                };
                let f = gradient_factor(&self.options, w, h, u, v);
                srgb[i] = [
                    linear_to_srgb_lut(lut, c[0] * f),
                    linear_to_srgb_lut(lut, c[1] * f),
                    linear_to_srgb_lut(lut, c[2] * f),
                ];
            }
        }
        // Blur, noise and quantisation, again only in the busy tiles (their outer ring is bare
        // table, so the pixels beyond them keep the background's values).
        let mut raw = self.cache.bg.clone();
        for (u, v) in tiles.iter().flat_map(pixels) {
            let i = v * w + u;
            let c = if self.options.blur {
                blur_busy(&srgb, &self.cache.bg_srgb, &zb, w, h, u, v)
            } else {
                srgb[i]
            };
            let n = self.cache.noise.get(i).copied().unwrap_or([0.0; 3]);
            raw[3 * i..3 * i + 3].copy_from_slice(&quantise(c, n));
        }
        let rgb = RgbImage::from_raw(cam.width, cam.height, raw)
            .unwrap_or_else(|| RgbImage::new(cam.width, cam.height));
        let top = cam.position[2] as f32;
        let depth = zb.z.iter().map(|z| top - z).collect();
        Frame { rgb, depth }
    }

    /// Rasterises one tube's capsules into the z-buffer. The segment id packs the tube index
    /// in its top 8 bits.
    fn raster_tube(&self, t: &Tube<'_>, seg_base: u32, tube: u8, zb: &mut ZBuffer) {
        let cam = &self.camera;
        let (w, h) = (cam.width as i64, cam.height as i64);
        let r = t.diameter / 2.0;
        let pts = t.centerline;
        let mut arc = 0.0f64;
        for k in 0..pts.len().saturating_sub(1) {
            let (a, b) = (pts[k], pts[k + 1]);
            let seg_len = (b - a).norm();
            let arc0 = arc;
            arc += seg_len;
            let (Some(pa), Some(pb)) = (cam.project(&a), cam.project(&b)) else {
                continue;
            };
            let depth_min = cam.depth_of(&a).min(cam.depth_of(&b)) - r;
            if depth_min <= 0.0 {
                continue;
            }
            let rpx = r * cam.fx.max(cam.fy) / depth_min + 2.0;
            let u0 = (pa.x.min(pb.x) - rpx).floor().max(0.0) as i64;
            let u1 = (pa.x.max(pb.x) + rpx).ceil().min(w as f64 - 1.0) as i64;
            let v0 = (pa.y.min(pb.y) - rpx).floor().max(0.0) as i64;
            let v1 = (pa.y.max(pb.y) + rpx).ceil().min(h as f64 - 1.0) as i64;
            if u0 > u1 || v0 > v1 {
                continue;
            }
            zb.mark(u0, u1, v0, v1);
            let ab = nalgebra::Vector2::new(b.x - a.x, b.y - a.y);
            let ab2 = ab.norm_squared();
            let dir = if ab2 > 1e-18 {
                ab / ab2.sqrt()
            } else {
                nalgebra::Vector2::new(1.0, 0.0)
            };
            let seg_id = ((tube as u32) << 24) | (seg_base + k as u32);
            for v in v0..=v1 {
                for u in u0..=u1 {
                    let pix = P2::new(u as f64 + 0.5, v as f64 + 0.5);
                    // First guess at the segment's mean height, then at the surface found.
                    let mut zg = 0.5 * (a.z + b.z) + r;
                    let mut hit = None;
                    for _ in 0..2 {
                        let p = cam.unproject(&pix, zg);
                        let ap = nalgebra::Vector2::new(p.x - a.x, p.y - a.y);
                        let tpar = if ab2 > 1e-18 {
                            (ap.dot(&ab) / ab2).clamp(0.0, 1.0)
                        } else {
                            0.0
                        };
                        let c = a + (b - a) * tpar;
                        let lat = nalgebra::Vector2::new(p.x - c.x, p.y - c.y);
                        let rho2 = lat.norm_squared();
                        if rho2 >= r * r {
                            hit = None;
                            break;
                        }
                        let hz = (r * r - rho2).sqrt();
                        zg = c.z + hz;
                        hit = Some((tpar, lat, hz, c.z + hz));
                    }
                    let Some((tpar, lat, hz, ztop)) = hit else {
                        continue;
                    };
                    let idx = (v * w + u) as usize;
                    if (ztop as f32) <= zb.z[idx] {
                        continue;
                    }
                    let signed = dir.x * lat.y - dir.y * lat.x;
                    zb.put(
                        idx,
                        Frag {
                            z: ztop as f32,
                            kind: KIND_ROPE,
                            seg: seg_id,
                            n: [(lat.x / r) as f32, (lat.y / r) as f32, (hz / r) as f32],
                            s: (arc0 + tpar * seg_len) as f32,
                            phi: (signed / r).clamp(-1.0, 1.0).asin() as f32,
                        },
                    );
                }
            }
        }
    }

    /// The fingers as two dark blocks with flat tops, when the gripper is below the camera.
    fn raster_gripper(&self, g: &super::Gripper, zb: &mut ZBuffer) {
        let cam = &self.camera;
        let top = g.pose.position.z + g.finger_length;
        if top >= cam.position[2] - 0.05 {
            return;
        }
        let (w, h) = (cam.width as usize, cam.height as usize);
        let half_w = g.finger_width / 2.0;
        let gap = if g.closed { 0.006 } else { g.opening / 2.0 };
        let thick = 0.012;
        let Some(c) = cam.project(&P3::new(g.pose.position.x, g.pose.position.y, top)) else {
            return;
        };
        let reach = (gap + thick + half_w) * cam.fx / (cam.position[2] - top) + 2.0;
        let u0 = (c.x - reach).floor().max(0.0) as usize;
        let v0 = (c.y - reach).floor().max(0.0) as usize;
        let u1 = ((c.x + reach).ceil() as usize).min(w.saturating_sub(1));
        let v1 = ((c.y + reach).ceil() as usize).min(h.saturating_sub(1));
        if c.x + reach < 0.0 || c.y + reach < 0.0 {
            return;
        }
        if u0 <= u1 && v0 <= v1 {
            zb.mark(u0 as i64, u1 as i64, v0 as i64, v1 as i64);
        }
        for v in v0..=v1 {
            for u in u0..=u1 {
                let p = cam.unproject(&P2::new(u as f64 + 0.5, v as f64 + 0.5), top);
                let l = g.pose.to_local(&p.coords);
                if l.x.abs() <= half_w && l.y.abs() >= gap && l.y.abs() <= gap + thick {
                    let idx = v * w + u;
                    if top as f32 > zb.z[idx] {
                        zb.put(
                            idx,
                            Frag {
                                z: top as f32,
                                kind: KIND_GRIPPER,
                                seg: u32::MAX,
                                n: [0.0, 0.0, 1.0],
                                s: 0.0,
                                phi: 0.0,
                            },
                        );
                    }
                }
            }
        }
    }

    /// For every table-plane pixel, the highest rope surface that projects onto it along the
    /// light direction, and which segment it is. Marks the tiles it touches busy.
    fn light_map(
        &self,
        tubes: &[Tube<'_>],
        bases: &[u32],
        light: &nalgebra::Vector3<f64>,
        zb: &mut ZBuffer,
    ) -> Vec<(f32, u32)> {
        let cam = &self.camera;
        let (w, h) = (cam.width as i64, cam.height as i64);
        // (0, 0) is "no blocker": every blocker is above the table (z > 0), and zeroed memory
        // is mapped lazily, so only the shadow's pages are touched.
        let mut map = vec![(0f32, 0u32); (w * h) as usize];
        let shift = |p: &P3| {
            P3::new(
                p.x - p.z * light.x / light.z,
                p.y - p.z * light.y / light.z,
                0.0,
            )
        };
        let px_per_m = cam.fx / cam.position[2];
        for (ti, t) in tubes.iter().enumerate() {
            let r = t.diameter / 2.0;
            let rpx = r * px_per_m;
            for k in 0..t.centerline.len().saturating_sub(1) {
                let (a, b) = (t.centerline[k], t.centerline[k + 1]);
                let (Some(pa), Some(pb)) = (cam.project(&shift(&a)), cam.project(&shift(&b)))
                else {
                    continue;
                };
                let u0 = (pa.x.min(pb.x) - rpx - 1.0).floor().max(0.0) as i64;
                let u1 = (pa.x.max(pb.x) + rpx + 1.0).ceil().min(w as f64 - 1.0) as i64;
                let v0 = (pa.y.min(pb.y) - rpx - 1.0).floor().max(0.0) as i64;
                let v1 = (pa.y.max(pb.y) + rpx + 1.0).ceil().min(h as f64 - 1.0) as i64;
                if u0 > u1 || v0 > v1 {
                    continue;
                }
                zb.mark(u0, u1, v0, v1);
                let ab = pb - pa;
                let ab2 = ab.norm_squared();
                let seg = ((ti as u32) << 24) | (bases[ti] + k as u32);
                for v in v0..=v1 {
                    for u in u0..=u1 {
                        let p = P2::new(u as f64 + 0.5, v as f64 + 0.5);
                        let tpar = if ab2 > 1e-12 {
                            ((p - pa).dot(&ab) / ab2).clamp(0.0, 1.0)
                        } else {
                            0.0
                        };
                        let q = pa + ab * tpar;
                        if (p - q).norm_squared() > rpx * rpx {
                            continue;
                        }
                        let z = (a.z + (b.z - a.z) * tpar + r) as f32;
                        let cell = &mut map[(v * w + u) as usize];
                        if z > cell.0 {
                            *cell = (z, seg);
                        }
                    }
                }
            }
        }
        map
    }
}

/// The table's texture: its value-noise lattices, hashed once.
struct TableTexture {
    warp: Lattice,
    grain: Lattice,
    blotch: Lattice,
    fine: Lattice,
    speck: Lattice,
}

impl TableTexture {
    fn new(x: (f64, f64), y: (f64, f64), seed: u64) -> TableTexture {
        let l = |fx: f64, fy: f64, s: u64| {
            Lattice::new((x.0 * fx, x.1 * fx), (y.0 * fy, y.1 * fy), seed ^ s)
        };
        TableTexture {
            warp: l(8.0, 8.0, 11),
            grain: l(3.0, 40.0, 5),
            blotch: l(12.0, 12.0, 3),
            fine: l(40.0, 40.0, 7),
            speck: l(600.0, 600.0, 13),
        }
    }

    /// The same factor as [`table_texture`].
    fn at(&self, x: f64, y: f64) -> f32 {
        let warp = self.warp.noise(x * 8.0, y * 8.0) as f64;
        let grain = ((y * 260.0 + warp * 6.0 + self.grain.noise(x * 3.0, y * 40.0) as f64 * 3.0)
            .sin()
            * 0.5
            + 0.5) as f32;
        let blotch =
            self.blotch.noise(x * 12.0, y * 12.0) * 0.6 + self.fine.noise(x * 40.0, y * 40.0) * 0.4;
        let speck = self.speck.noise(x * 600.0, y * 600.0);
        0.78 + 0.12 * grain + 0.16 * blotch + 0.06 * speck
    }
}

/// The table's texture factor at a table point: grain along x, slow blotches, fine speckle.
#[cfg(test)]
fn table_texture(x: f64, y: f64, seed: u64) -> f32 {
    let warp = value_noise(x * 8.0, y * 8.0, seed ^ 11) as f64;
    let grain = ((y * 260.0 + warp * 6.0 + value_noise(x * 3.0, y * 40.0, seed ^ 5) as f64 * 3.0)
        .sin()
        * 0.5
        + 0.5) as f32;
    let blotch = value_noise(x * 12.0, y * 12.0, seed ^ 3) * 0.6
        + value_noise(x * 40.0, y * 40.0, seed ^ 7) * 0.4;
    let speck = value_noise(x * 600.0, y * 600.0, seed ^ 13);
    0.78 + 0.12 * grain + 0.16 * blotch + 0.06 * speck
}

/// The ground truth of a rendered world (docs/formats.md, "Render truth"): the centreline in
/// the table frame and in pixels, the knot graph with every segment's contour in both, where the
/// rope leaves the image (the standing end's side), and the camera.
pub fn truth_json(
    world: &World,
    camera: &Camera,
    seed: u64,
) -> Result<serde_json::Value, crate::knot::GraphError> {
    let r = |x: f64| (x * 1e6).round() / 1e6;
    let centerline = world.centerline();
    let mut graph = world.knot_graph()?;
    graph.attach_pixels(|p| camera.project(p));
    let pixels: Vec<serde_json::Value> = centerline
        .iter()
        .map(|p| match camera.project(p) {
            Some(q) => serde_json::json!([r(q.x), r(q.y)]),
            None => serde_json::Value::Null,
        })
        .collect();
    // The first centreline point (from the standing end) inside the image: where vision
    // finds the rope at the border.
    let entry = centerline
        .iter()
        .filter_map(|p| camera.project(p))
        .find(|q| camera.contains(q))
        .map(|q| serde_json::json!([r(q.x), r(q.y)]));
    Ok(serde_json::json!({
        "format": "knotwork-render-truth",
        "version": 1,
        "seed": seed,
        "time": r(world.time),
        "rope": world.rope.spec,
        "segments": world.rope.segments(),
        "diameter": world.diameter(),
        "table": world.table,
        "camera": camera,
        "centerline": centerline.iter().map(|p| [r(p.x), r(p.y), r(p.z)]).collect::<Vec<_>>(),
        "centerline_pixels": pixels,
        "border_entry_pixel": entry,
        "graph": graph.to_json(),
        "gauss_code": graph.gauss_code(),
        "crossings": graph.crossings.len(),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cached_lattice_noise_is_value_noise() {
        let tex = TableTexture::new((-0.45, 0.45), (-0.34, 0.34), 7);
        for k in 0..500 {
            let x = -0.45 + 0.9 * (k as f64 * 0.618_034).fract();
            let y = -0.34 + 0.68 * (k as f64 * 0.414_214).fract();
            assert_eq!(tex.at(x, y), table_texture(x, y, 7), "at ({x}, {y})");
            assert_eq!(
                tex.speck.noise(x * 600.0, y * 600.0),
                value_noise(x * 600.0, y * 600.0, 7 ^ 13)
            );
        }
    }

    #[test]
    fn srgb_table_matches_the_formula() {
        let lut = srgb_lut();
        for k in 0..=5000 {
            let c = k as f32 / 2500.0;
            let exact = c.powf(1.0 / 2.2) * 255.0;
            let got = linear_to_srgb_lut(lut, c);
            assert!((got - exact).abs() < 0.05, "{c}: {got} vs {exact}");
        }
        assert_eq!(linear_to_srgb_lut(lut, -1.0), 0.0);
        assert!((linear_to_srgb_lut(lut, 9.0) - 9f32.powf(1.0 / 2.2) * 255.0).abs() < 1e-3);
    }
}
