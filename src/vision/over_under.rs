//! Which strand is over at a crossing.
//!
//! From a depth image (smaller depth = nearer the camera = higher): the over strand is lifted
//! near the crossing while the under strand lies on the table, so the strand whose centreline
//! is nearer the camera just outside the shared patch is over. The samples start far enough out
//! that the under strand has left the over strand's footprint: 0.6 widths / sin(crossing angle).
//!
//! From intensity alone (after mBEST): the over strand's surface runs unbroken through the
//! crossing, while the under strand's centreline passes the over strand's edges and shadow, so
//! the strand whose colour varies least along its centreline through the crossing is over.

use super::threshold::Channel;
use crate::geometry::{P2, V2, cross2};

/// A depth image: one value per pixel, any encoding in which smaller means nearer the camera
/// (metres, millimetres, or a 16-bit PNG of either).
#[derive(Clone, Debug, PartialEq)]
pub struct DepthMap {
    pub width: usize,
    pub height: usize,
    pub data: Vec<f32>,
}

impl DepthMap {
    /// Bilinear depth; `None` outside the image or where the depth is not finite.
    pub fn sample(&self, p: P2) -> Option<f32> {
        if p.x < 0.0 || p.y < 0.0 {
            return None;
        }
        let (x, y) = (p.x.floor() as usize, p.y.floor() as usize);
        if x + 1 >= self.width || y + 1 >= self.height {
            return None;
        }
        let (tx, ty) = ((p.x - x as f64) as f32, (p.y - y as f64) as f32);
        let i = y * self.width + x;
        let d = &self.data;
        let a = d[i] + (d[i + 1] - d[i]) * tx;
        let b = d[i + self.width] + (d[i + self.width + 1] - d[i + self.width]) * tx;
        let v = a + (b - a) * ty;
        v.is_finite().then_some(v)
    }
}

/// How far from the crossing the strands are compared: out of the shared patch.
fn window(width: f64, a: V2, b: V2) -> (f64, f64) {
    let sin = cross2(&a, &b).abs().clamp(0.2, 1.0);
    let near = (0.6 * width / sin).min(3.0 * width);
    (near, near + 0.8 * width)
}

/// `Some(true)` when the first strand is over, by depth; `None` when the depth says nothing.
pub fn first_over_by_depth(
    depth: &DepthMap,
    width: f64,
    first: &dyn Fn(f64) -> P2,
    second: &dyn Fn(f64) -> P2,
    dirs: (V2, V2),
) -> Option<bool> {
    let (near, far) = window(width, dirs.0, dirs.1);
    let mean = |f: &dyn Fn(f64) -> P2| {
        let (mut s, mut n) = (0.0f64, 0usize);
        let steps = 6;
        for k in 0..=steps {
            let t = near + (far - near) * k as f64 / steps as f64;
            for sgn in [-1.0, 1.0] {
                if let Some(v) = depth.sample(f(sgn * t)) {
                    s += v as f64;
                    n += 1;
                }
            }
        }
        (n > 0).then(|| s / n as f64)
    };
    let (a, b) = (mean(first)?, mean(second)?);
    ((a - b).abs() > 1e-12).then_some(a < b)
}

/// `true` when the first strand is over, judged from the image alone. Two cues, both read on
/// each strand's own centreline just outside the shared patch (where the other strand no
/// longer covers it): the under strand is shaded there (the over strand's shadow and the
/// occlusion beside it make it look closer to the background), and its colour varies more
/// (mBEST: the strand whose colour varies least through the crossing is over).
pub fn first_over_by_intensity(
    ch: &Channel,
    width: f64,
    first: &dyn Fn(f64) -> P2,
    second: &dyn Fn(f64) -> P2,
    dirs: (V2, V2),
) -> bool {
    let (near, far) = window(width, dirs.0, dirs.1);
    let score = |f: &dyn Fn(f64) -> P2| {
        let steps = 8;
        let (mut s, mut s2, mut n) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..=steps {
            let t = near * 0.7 + (far - near * 0.7) * k as f64 / steps as f64;
            for sgn in [-1.0, 1.0] {
                let v = ch.sample(f(sgn * t)) as f64;
                s += v;
                s2 += v * v;
                n += 1.0;
            }
        }
        let m = s / n;
        let sd = (s2 / n - m * m).max(0.0).sqrt();
        // Brighter (farther from the background) and steadier is over.
        m - sd
    };
    score(first) >= score(second)
}
