//! Which strand is over at a crossing.
//!
//! From a depth image (smaller depth = nearer the camera = higher): the over strand is lifted
//! near the crossing while the under strand lies on the table, so the strand whose centreline
//! is nearer the camera just outside the shared patch is over. The samples start where the
//! under strand has left the over strand's footprint: its midline 0.7 widths from the other's.
//! Where the mean depths there tell nothing (a limp over strand back on the table over most
//! of its samples), the strand flat on the table is under if the other's first samples show
//! a lift.
//!
//! From intensity alone (after mBEST): the over strand's surface runs unbroken through the
//! crossing, so over the shared patch the image varies least along the over strand's direction
//! (see `first_over_by_intensity`).

use crate::geometry::{P2, V2, cross2, distance_to_polyline};
use image::RgbImage;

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

/// One strand through a crossing, for judging it by depth: its midline point at `t` px of arc
/// from the crossing (either way), and whether its depth may be sampled there.
pub struct Strand<'a> {
    pub at: &'a dyn Fn(f64) -> P2,
    pub sampled: &'a dyn Fn(f64) -> bool,
}

/// How far out along a strand the samples are looked for (rope widths).
const SEPARATION_REACH: f64 = 6.0;
/// How far a strand's midline must be from the other's to be sampled (rope widths): the
/// crest search (`CREST_REACH` either side) then stays out of the other's footprint.
const SEPARATION: f64 = 0.7;
/// How far either side of the midline the crest is looked for (rope widths).
const CREST_REACH: f64 = 0.2;
/// The least difference of the strands' depths that is taken as one lifted over the other,
/// as a fraction of the rope's height above the table: two strands both lying on the table
/// differ by less (a rendered depth differs by rounding; a sensor's by its noise).
const SIGNIFICANT: f64 = 0.05;

/// Where along `own`, on the side `sign` of the crossing, the depth is sampled, each point
/// with the strand's normal there: the first 0.8 width of arc whose midline is at least
/// [`SEPARATION`] widths from the other strand's, out to [`SEPARATION_REACH`] widths.
/// Measured, not predicted from the crossing angle: where the tracker drew the two midlines
/// through a merged stretch together, or the strands curve, the angle at the meeting says
/// little about where they part, and samples taken while they still coincide read the same
/// pixels for both.
fn separated_samples(own: &Strand, other: &[P2], width: f64, sign: f64) -> Vec<(P2, V2)> {
    let step = 0.5f64.max(width / 12.0);
    let mut out = Vec::new();
    let mut from = None;
    let mut t = 0.0;
    while t <= SEPARATION_REACH * width {
        let p = (own.at)(sign * t);
        match from {
            None if distance_to_polyline(p, other) >= SEPARATION * width => from = Some(t),
            Some(f) if t - f > 0.8 * width => break,
            _ => {}
        }
        if from.is_some() && (own.sampled)(sign * t) {
            let d = (own.at)(sign * t + 1.0) - (own.at)(sign * t - 1.0);
            let n = if d.norm() > 1e-9 {
                V2::new(-d.y, d.x) / d.norm()
            } else {
                V2::zeros()
            };
            out.push((p, n));
        }
        t += step;
    }
    out
}

/// The depth of the rope's crest near `p`: the nearest depth across the strand within
/// [`CREST_REACH`] widths of the midline, which may run a pixel or two off the crest (where
/// the tracker bent it through a merged stretch) and read the rope's flank.
fn crest_depth(depth: &DepthMap, p: P2, normal: V2, width: f64) -> Option<f32> {
    (-2..=2)
        .filter_map(|k| depth.sample(p + normal * (k as f64 * 0.5 * CREST_REACH * width)))
        .reduce(f32::min)
}

/// `Some(true)` when the first strand is over, by depth; `None` when the depth says nothing
/// (nothing to sample, or no significant difference). The over strand is lifted near the
/// crossing while the under strand lies on the table, so the strand whose crest is nearer
/// the camera just where the two have parted is over. The strands say where not to sample
/// (`Strand::sampled`): near and past an end of the midline on the image border, a crossing
/// next to the border is judged from the side of it in view (the end point, sampled again and
/// again, would outweigh the rest, and the midline is extrapolated to the border there, maybe
/// along the rope's edge, reading the table).
pub fn first_over_by_depth(
    depth: &DepthMap,
    width: f64,
    first: &Strand,
    second: &Strand,
) -> Option<bool> {
    // Each strand's midline over the reach and a width beyond, a point about every pixel.
    let polyline = |s: &Strand| {
        let u = (SEPARATION_REACH + 1.0) * width;
        let n = u.ceil() as i32;
        (-n..=n)
            .map(|k| (s.at)(k as f64 * u / n as f64))
            .collect::<Vec<_>>()
    };
    let (line1, line2) = (polyline(first), polyline(second));
    // Each strand's mean crest depth over its samples, and its nearest (its highest lift).
    let crests = |own: &Strand, other: &[P2]| {
        let (mut s, mut n, mut top) = (0.0f64, 0usize, f64::INFINITY);
        for sign in [-1.0, 1.0] {
            for (p, normal) in separated_samples(own, other, width, sign) {
                if let Some(v) = crest_depth(depth, p, normal, width) {
                    s += v as f64;
                    n += 1;
                    top = top.min(v as f64);
                }
            }
        }
        (n > 0).then(|| (s / n as f64, top))
    };
    let ((a, a_top), (b, b_top)) = (crests(first, &line2)?, crests(second, &line1)?);
    // The table's depth: the farthest on a ring two and a half widths about the crossing.
    let c = (first.at)(0.0);
    let table = (0..24)
        .filter_map(|k| {
            let angle = k as f64 * std::f64::consts::TAU / 24.0;
            depth.sample(c + V2::new(angle.cos(), angle.sin()) * (2.5 * width))
        })
        .map(f64::from)
        .reduce(f64::max);
    let height = table.map_or(0.0, |t| (t - a.max(b)).max(0.0));
    if (a - b).abs() > SIGNIFICANT * height && a != b {
        return Some(a < b);
    }
    // Where the strands part at a shallow angle, the samples begin several widths out, and a
    // limp rope's over strand may be back on the table over most of them (both means read
    // the table): its first samples, where it comes off the other strand, still show the
    // lift, while the under strand lies flat on the table over all of its samples. (Where
    // both show some lift, as two strands twisted about each other do, this says nothing.)
    let height = table.map_or(0.0, |t| (t - a_top.min(b_top)).max(0.0));
    let noise = SIGNIFICANT * height;
    let flat = |mean: f64, top: f64| mean - top <= noise;
    match (flat(a, a_top), flat(b, b_top)) {
        (true, false) if a_top - b_top > noise => Some(false),
        (false, true) if b_top - a_top > noise => Some(true),
        _ => None,
    }
}

/// `true` when the first strand is over, judged from the image alone (after mBEST: the over
/// strand's surface runs unbroken through the crossing). Over the patch the two strands share,
/// the over strand's surface is what the camera sees, and a tube's shading and colour hardly
/// change along its own axis, while across it they run from one dark flank over the lit top to
/// the other flank and on to the under strand beyond its edge. So the colour gradient energy
/// along each strand's direction is summed over the patch (every quarter pixel on a thin rope,
/// differences half a pixel either side, all three channels): the strand along which the image varies
/// least is over. Measured on the rendered benchmark this agrees with the depth image at about
/// 94 % of crossings, against 82 % for comparing the strands' darkest centreline values.
pub fn first_over_by_intensity(
    image: &RgbImage,
    width: f64,
    first: &dyn Fn(f64) -> P2,
    second: &dyn Fn(f64) -> P2,
    dirs: (V2, V2),
) -> bool {
    let (d1, d2) = dirs;
    let sin = cross2(&d1, &d2).abs().clamp(0.3, 1.0);
    let c0 = P2::from((first(0.0).coords + second(0.0).coords) * 0.5);
    let (n1, n2) = (V2::new(-d1.y, d1.x), V2::new(-d2.y, d2.x));
    let band = 0.4 * width;
    let lim = 0.8 * width / sin + 2.0;
    let h = 0.5;
    let (mut e1, mut e2) = (0.0f64, 0.0f64);
    // Every quarter pixel on thin ropes; about 28 samples across a wide one.
    let step = (width / 28.0).max(0.25);
    let n = (2.0 * lim / step).ceil() as i32;
    for iy in 0..=n {
        let y = -lim + iy as f64 * step;
        for ix in 0..=n {
            let q = V2::new(-lim + ix as f64 * step, y);
            if q.dot(&n1).abs() >= band || q.dot(&n2).abs() >= band {
                continue;
            }
            let p = c0 + q;
            let (Some(a1), Some(b1), Some(a2), Some(b2)) = (
                rgb_at(image, p + d1 * h),
                rgb_at(image, p - d1 * h),
                rgb_at(image, p + d2 * h),
                rgb_at(image, p - d2 * h),
            ) else {
                continue;
            };
            for k in 0..3 {
                e1 += ((a1[k] - b1[k]) as f64).powi(2);
                e2 += ((a2[k] - b2[k]) as f64).powi(2);
            }
        }
    }
    e1 <= e2
}

/// Bilinear RGB at a sub-pixel position (pixel centres at integer coordinates); `None` outside.
fn rgb_at(image: &RgbImage, p: P2) -> Option<[f32; 3]> {
    if p.x < 0.0 || p.y < 0.0 {
        return None;
    }
    // Truncation is the floor here (p ≥ 0), and a cast, where `f64::floor` is a library
    // call on baseline x86-64; the pixels are read from the raw buffer, a row pair at a time.
    let (x, y) = (p.x as usize, p.y as usize);
    let (w, h) = (image.width() as usize, image.height() as usize);
    if x + 1 >= w || y + 1 >= h {
        return None;
    }
    let (tx, ty) = ((p.x - x as f64) as f32, (p.y - y as f64) as f32);
    let raw = image.as_raw();
    let i = 3 * (y * w + x);
    let (top, bottom) = (&raw[i..i + 6], &raw[i + 3 * w..i + 3 * w + 6]);
    let lerp = |k: usize| {
        let t = top[k] as f32 + (top[k + 3] as f32 - top[k] as f32) * tx;
        let b = bottom[k] as f32 + (bottom[k + 3] as f32 - bottom[k] as f32) * tx;
        t + (b - t) * ty
    };
    Some([lerp(0), lerp(1), lerp(2)])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight strand: a point, its direction, and its lift along it from that point.
    type Straight<'a> = (P2, V2, &'a dyn Fn(f64) -> f64);

    /// A table at 1.5 m seen from above with round straight strands of `d` px (1 px = 1 mm)
    /// on it.
    fn scene(size: usize, d: f64, strands: &[Straight]) -> DepthMap {
        let r = d / 2.0;
        let mut data = vec![1.5f32; size * size];
        for y in 0..size {
            for x in 0..size {
                let p = P2::new(x as f64, y as f64);
                for (c, dir, lift) in strands {
                    let t = (p - c).dot(dir);
                    let off = (p - (c + dir * t)).norm();
                    if off < r {
                        let top = r + lift(t) + (r * r - off * off).sqrt();
                        let z = (1.5 - top / 1000.0) as f32;
                        let v = &mut data[y * size + x];
                        *v = v.min(z);
                    }
                }
            }
        }
        DepthMap {
            width: size,
            height: size,
            data,
        }
    }

    /// The benchmark's lift of an over strand: a diameter at the crossing, none 2.5 out.
    fn bump(d: f64) -> impl Fn(f64) -> f64 {
        move |t: f64| {
            let x = (t / (2.5 * d)).clamp(-1.0, 1.0) * std::f64::consts::FRAC_PI_2;
            d * x.cos().powi(2)
        }
    }

    fn judge(depth: &DepthMap, d: f64, a: (P2, V2), b: (P2, V2)) -> Option<bool> {
        let fa = |t: f64| a.0 + a.1 * t;
        let fb = |t: f64| b.0 + b.1 * t;
        let all = |_: f64| true;
        let first = Strand {
            at: &fa,
            sampled: &all,
        };
        let second = Strand {
            at: &fb,
            sampled: &all,
        };
        first_over_by_depth(depth, d, &first, &second)
    }

    fn dir(degrees: f64) -> V2 {
        let a = degrees.to_radians();
        V2::new(a.cos(), a.sin())
    }

    #[test]
    fn the_lifted_strand_is_over_at_steep_and_shallow_crossings() {
        let (c, d) = (P2::new(60.0, 60.0), 8.0);
        let flat = |_: f64| 0.0;
        let lift = bump(d);
        for angle in [90.0, 45.0, 30.0] {
            let (a, b) = ((c, dir(0.0)), (c, dir(angle)));
            let depth = scene(120, d, &[(a.0, a.1, &flat), (b.0, b.1, &lift)]);
            assert_eq!(
                judge(&depth, d, a, b),
                Some(false),
                "{angle}°, second lifted"
            );
            assert_eq!(judge(&depth, d, b, a), Some(true), "{angle}°, first lifted");
        }
        // At 20° the strands part 2 diameters out, where the benchmark's over strand is down
        // to a twentieth of a diameter: too little to be sure of, so the depth may abstain,
        // but it never names the wrong strand.
        let (a, b) = ((c, dir(0.0)), (c, dir(20.0)));
        let depth = scene(120, d, &[(a.0, a.1, &flat), (b.0, b.1, &lift)]);
        assert_ne!(judge(&depth, d, a, b), Some(true));
        assert_ne!(judge(&depth, d, b, a), Some(false));
    }

    /// A limp rope's lift of an over strand: a diameter at the crossing, none `reach`
    /// diameters out.
    fn limp(d: f64, reach: f64) -> impl Fn(f64) -> f64 {
        move |t: f64| {
            let x = (t / (reach * d)).clamp(-1.0, 1.0) * std::f64::consts::FRAC_PI_2;
            d * x.cos().powi(2)
        }
    }

    #[test]
    fn a_limp_over_strand_back_on_the_table_is_told_by_where_it_leaves_the_other() {
        // A limp over strand is back on the table a diameter and a half or so out, and where
        // the strands cross at 30-40° they part (0.7 widths apart) little before that: the
        // two strands' mean depths over their samples differ too little to tell (as the
        // depth was read before), but the over strand's first samples still show its lift,
        // and the under strand is flat on the table.
        let (c, d) = (P2::new(60.0, 60.0), 8.0);
        let flat = |_: f64| 0.0;
        for (reach, angle) in [(1.5, 35.0), (1.5, 40.0), (1.8, 30.0)] {
            let lift = limp(d, reach);
            let (a, b) = ((c, dir(0.0)), (c, dir(angle)));
            let depth = scene(120, d, &[(a.0, a.1, &flat), (b.0, b.1, &lift)]);
            assert_eq!(judge(&depth, d, a, b), Some(false), "{angle}°, {reach}");
            assert_eq!(judge(&depth, d, b, a), Some(true), "{angle}°, {reach}");
        }
    }

    #[test]
    fn two_strands_lifted_alike_say_nothing() {
        // Two strands twisted about each other are both lifted near their crossings: neither
        // lies flat on the table, and which one is over is not read from their crests.
        let (c, d) = (P2::new(60.0, 60.0), 8.0);
        let lift = limp(d, 1.8);
        let (a, b) = ((c, dir(0.0)), (c, dir(30.0)));
        let depth = scene(120, d, &[(a.0, a.1, &lift), (b.0, b.1, &lift)]);
        assert_eq!(judge(&depth, d, a, b), None);
        assert_eq!(judge(&depth, d, b, a), None);
    }

    #[test]
    fn a_midline_off_the_crest_still_reads_the_crest() {
        // Both strands on the table, one midline drawn 2.5 px (a third of a width) to the
        // side, as next to a merged stretch: read there, its flank is 0.9 mm deeper than its
        // crest and it would look like the under strand.
        let (c, d) = (P2::new(60.0, 60.0), 8.0);
        let flat = |_: f64| 0.0;
        let (a, b) = ((c, dir(0.0)), (c, dir(35.0)));
        let depth = scene(120, d, &[(a.0, a.1, &flat), (b.0, b.1, &flat)]);
        let b_off = (c + V2::new(-b.1.y, b.1.x) * 2.5, b.1);
        assert_eq!(judge(&depth, d, a, b_off), None);
        assert_eq!(judge(&depth, d, b_off, a), None);
    }

    #[test]
    fn strands_both_on_the_table_say_nothing() {
        // No strand lifted (two strands side by side whose midlines the tracker made cross):
        // the depth gives no answer, and the intensity is asked instead.
        let (c, d) = (P2::new(60.0, 60.0), 8.0);
        let flat = |_: f64| 0.0;
        let (a, b) = ((c, dir(0.0)), (c, dir(30.0)));
        let depth = scene(120, d, &[(a.0, a.1, &flat), (b.0, b.1, &flat)]);
        assert_eq!(judge(&depth, d, a, b), None);
    }
}
