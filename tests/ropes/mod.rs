//! Rope centrelines built as smooth 3-D curves for the identity tests: closed knots cut open
//! on their outer face with tails pulled outward, closed braids, and a slipped overhand.
#![allow(dead_code)]

use knotwork::geometry::P3;
use std::f64::consts::{PI, TAU};

/// A closed curve `f` on [0, 2π) cut open at the parameter of largest top-down radius (a point
/// on the outer face of its diagram), sampled with `n` points, with straight tails of length
/// `tail` leaving outward and slightly apart so they cross nothing.
pub fn open_closed_curve(f: &dyn Fn(f64) -> P3, n: usize, tail: f64) -> Vec<P3> {
    let probe = 4000;
    let cut = (0..probe)
        .map(|i| i as f64 / probe as f64 * TAU)
        .max_by(|a, b| {
            let (pa, pb) = (f(*a), f(*b));
            (pa.x.hypot(pa.y)).total_cmp(&pb.x.hypot(pb.y))
        })
        .unwrap_or(0.0);
    let gap = 0.01;
    let mut pts: Vec<P3> = (0..n)
        .map(|i| f(cut + gap + (TAU - 2.0 * gap) * i as f64 / (n - 1) as f64))
        .collect();
    let (s, e) = (pts[0], pts[n - 1]);
    let c = f(cut);
    let out = nalgebra::Vector2::new(c.x, c.y).normalize();
    let t = nalgebra::Vector2::new(s.x - e.x, s.y - e.y).normalize();
    let steps = 20;
    let mut start_tail: Vec<P3> = (1..=steps)
        .rev()
        .map(|k| {
            let d = (out + t * 0.3) * tail * k as f64 / steps as f64;
            P3::new(s.x + d.x, s.y + d.y, s.z)
        })
        .collect();
    let end_tail: Vec<P3> = (1..=steps)
        .map(|k| {
            let d = (out - t * 0.3) * tail * k as f64 / steps as f64;
            P3::new(e.x + d.x, e.y + d.y, e.z)
        })
        .collect();
    start_tail.append(&mut pts);
    start_tail.extend(end_tail);
    start_tail
}

/// Trefoil (sin t + 2 sin 2t, cos t − 2 cos 2t, −sin 3t), `scale` metres per unit.
pub fn trefoil(scale: f64, mirror: bool) -> impl Fn(f64) -> P3 {
    let m = if mirror { -1.0 } else { 1.0 };
    move |t: f64| {
        P3::new(
            scale * (t.sin() + 2.0 * (2.0 * t).sin()),
            scale * (t.cos() - 2.0 * (2.0 * t).cos()),
            m * scale * 0.5 * (-(3.0 * t).sin()),
        )
    }
}

/// Figure-eight knot ((2 + cos 2t) cos 3t, (2 + cos 2t) sin 3t, sin 4t).
pub fn figure_eight(scale: f64) -> impl Fn(f64) -> P3 {
    move |t: f64| {
        let r = 2.0 + (2.0 * t).cos();
        P3::new(
            scale * r * (3.0 * t).cos(),
            scale * r * (3.0 * t).sin(),
            scale * 0.5 * (4.0 * t).sin(),
        )
    }
}

/// An overhand knot: the trefoil cut open, tails of 0.3 m. `mirror` flips every crossing.
pub fn overhand(n: usize, mirror: bool) -> Vec<P3> {
    open_closed_curve(&trefoil(0.05, mirror), n, 0.3)
}

/// A figure-eight knot rope.
pub fn figure_eight_rope(n: usize) -> Vec<P3> {
    open_closed_curve(&figure_eight(0.04), n, 0.3)
}

/// The closed braid on `strands` strands as a 3-D curve around the z axis (strand position p
/// at radius 0.1 + 0.03 p, position 0 innermost = leftmost when walking counterclockwise),
/// one angular section per generator after a rest section; the over strand bumps up. Cut open
/// on the outermost strand in the rest section, tails pulled outward.
pub fn braid_rope(strands: usize, word: &[i32], per_section: usize, tail: f64) -> Vec<P3> {
    let sections = word.len() + 1;
    let dth = TAU / sections as f64;
    let radius = |p: f64| 0.1 + 0.03 * p;
    // Follow the strand that starts at the outermost position.
    let mut pos = strands - 1;
    let mut pts = Vec::new();
    let mut first = true;
    loop {
        for sec in 0..sections {
            let g = if sec == 0 { 0 } else { word[sec - 1] };
            let i = g.unsigned_abs() as usize;
            let (from, to, z_sign) = if i != 0 && pos == i - 1 {
                (pos, pos + 1, if g > 0 { 1.0 } else { -1.0 })
            } else if i != 0 && pos == i {
                (pos, pos - 1, if g > 0 { -1.0 } else { 1.0 })
            } else {
                (pos, pos, 0.0)
            };
            // In the rest section of the first turn, start half way (the cut).
            let k0 = if first && sec == 0 {
                per_section / 2
            } else {
                0
            };
            for k in k0..per_section {
                let s = k as f64 / per_section as f64;
                let th = dth * (sec as f64 + s);
                let blend = 0.5 - 0.5 * (PI * s).cos();
                let r = radius(from as f64 + (to as f64 - from as f64) * blend);
                let z = 0.01 * z_sign * (PI * s).sin();
                pts.push(P3::new(r * th.cos(), r * th.sin(), z));
            }
            pos = to;
            first = false;
        }
        if pos == strands - 1 {
            break;
        }
    }
    // Finish the rest section up to the cut.
    for k in 0..per_section / 2 {
        let th = dth * (k as f64 / per_section as f64);
        let r = radius((strands - 1) as f64);
        pts.push(P3::new(r * th.cos(), r * th.sin(), 0.0));
    }
    // Tails: outward, spreading apart along the tangent.
    let (s, e) = (pts[0], pts[pts.len() - 1]);
    let th = dth * 0.5;
    let out = nalgebra::Vector2::new(th.cos(), th.sin());
    let tan = nalgebra::Vector2::new(-th.sin(), th.cos());
    let steps = 20;
    let mut rope: Vec<P3> = (1..=steps)
        .rev()
        .map(|k| {
            let d = (out + tan * 0.3) * tail * k as f64 / steps as f64;
            P3::new(s.x + d.x, s.y + d.y, s.z)
        })
        .collect();
    rope.extend(pts);
    rope.extend((1..=steps).map(|k| {
        let d = (out - tan * 0.3) * tail * k as f64 / steps as f64;
        P3::new(e.x + d.x, e.y + d.y, e.z)
    }));
    rope
}

/// A stevedore knot (6_1): the closed braid σ1⁻¹σ2⁻¹σ1σ3σ2⁻¹σ3σ1⁻¹ (a conjugate of the
/// Knot Atlas word), cut open.
pub fn stevedore(per_section: usize) -> Vec<P3> {
    braid_rope(4, &[-1, -2, 1, 3, -2, 3, -1], per_section, 0.3)
}

/// A slipped overhand (slip knot): the overhand's last tuck through its loop is made with a
/// bight — the rope goes through, turns back and returns alongside itself, so the free end
/// stays on the near side of the loop. Closed, it is the unknot.
pub fn slip_knot(n: usize) -> Vec<P3> {
    let rope = overhand(n, false);
    let g = knotwork::knot::KnotGraph::from_centerline(&rope).expect("overhand builds");
    // The last two passages are the tuck through the loop.
    let p = &g.passages;
    let s_a = 0.5 * (p[p.len() - 3].arc_length + p[p.len() - 2].arc_length);
    let s_b = p[p.len() - 1].arc_length + 0.01;
    let line = &g.centerline;
    let out: Vec<P3> = rope
        .iter()
        .copied()
        .zip(line.cumulative().iter().copied())
        .take_while(|(_, s)| *s <= s_b)
        .map(|(q, _)| q)
        .collect();
    let mut pts = out.clone();
    // Return alongside, offset 4 mm to the left of the outgoing direction, same heights.
    let offset = 0.004;
    let back: Vec<(P3, f64)> = rope
        .iter()
        .copied()
        .zip(line.cumulative().iter().copied())
        .filter(|(_, s)| *s >= s_a && *s <= s_b)
        .collect();
    let mut ret = Vec::new();
    for w in back.windows(2).rev() {
        let (a, b) = (w[0].0, w[1].0);
        let d = nalgebra::Vector2::new(b.x - a.x, b.y - a.y).normalize();
        let left = nalgebra::Vector2::new(-d.y, d.x) * offset;
        ret.push(P3::new(a.x + left.x, a.y + left.y, a.z));
    }
    // The bight's turn: a half circle from the outgoing end to the first return point.
    let (end, first_back) = (pts[pts.len() - 1], ret[0]);
    let mid = P3::new(
        0.5 * (end.x + first_back.x),
        0.5 * (end.y + first_back.y),
        end.z,
    );
    let tip = {
        let a = pts[pts.len() - 2];
        let d = nalgebra::Vector2::new(end.x - a.x, end.y - a.y).normalize() * offset;
        P3::new(mid.x + d.x, mid.y + d.y, end.z)
    };
    pts.push(tip);
    pts.extend(ret);
    pts
}

/// A bowline (ABOK #1010), laid out flat and seen from above: the standing part comes down
/// the y axis and forms the small loop (its continuation on top), the eye hangs below, the tail
/// comes up through the loop, goes behind the standing part and back in front of it, and down
/// through the loop again, ending inside the eye beside its own upward part.
///
/// The path is drawn in the plane first; over/under is stated per crossing (by where it is),
/// and the heights are then made from that: each over passage bumps up, each under passage
/// dips, so the file carries ordinary 3-D points.
pub fn bowline(per_metre: f64) -> Vec<P3> {
    let way: &[(f64, f64)] = &[
        // Standing part, down the y axis.
        (0.0, 0.50),
        (0.0, 0.30),
        (0.0, 0.10),
        // The small loop, counterclockwise seen from above, crossing over the standing part.
        (-0.015, 0.088),
        (-0.035, 0.09),
        (-0.055, 0.105),
        (-0.06, 0.125),
        (-0.05, 0.148),
        (-0.03, 0.158),
        (-0.01, 0.152),
        (0.01, 0.137),
        (0.035, 0.12),
        // The eye.
        (0.06, 0.08),
        (0.075, -0.05),
        (0.06, -0.17),
        (0.0, -0.25),
        (-0.06, -0.17),
        (-0.075, -0.05),
        (-0.05, 0.01),
        (-0.03, 0.04),
        (-0.025, 0.06),
        // Up through the loop, behind the standing part, back in front of it.
        (-0.025, 0.12),
        (-0.025, 0.22),
        (-0.015, 0.245),
        (0.01, 0.25),
        (0.03, 0.235),
        (0.025, 0.21),
        (0.005, 0.203),
        (-0.012, 0.19),
        // Down through the loop, ending in the eye.
        (-0.012, 0.12),
        (-0.012, 0.04),
    ];
    let mut flat: Vec<P3> = Vec::new();
    for w in way.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let k = ((len * per_metre).ceil() as usize).max(1);
        for i in 0..k {
            let f = i as f64 / k as f64;
            flat.push(P3::new(a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f, 0.0));
        }
    }
    let last = way[way.len() - 1];
    flat.push(P3::new(last.0, last.1, 0.0));
    // Crossings by place: whether the passage nearer the standing end is the over one.
    let table: [((f64, f64), bool); 7] = [
        ((0.0, 0.248), true),      // tail behind the standing part
        ((0.0, 0.199), false),     // tail in front of the standing part
        ((0.0, 0.1445), false),    // the loop's continuation over the standing part
        ((-0.012, 0.0904), true),  // tail going down, under the loop's lower side
        ((-0.025, 0.089), true),   // tail coming up, under the loop's lower side
        ((-0.025, 0.1565), false), // tail coming up, over the loop's upper side
        ((-0.012, 0.1526), false), // tail going down, over the loop's upper side
    ];
    let rule = |r: &knotwork::knot::RawCrossing| {
        let best = table
            .iter()
            .min_by(|a, b| {
                let da = (a.0.0 - r.at.x).hypot(a.0.1 - r.at.y);
                let db = (b.0.0 - r.at.x).hypot(b.0.1 - r.at.y);
                da.total_cmp(&db)
            })
            .map(|t| t.1)
            .unwrap_or(true);
        Ok(best)
    };
    let g = knotwork::knot::KnotGraph::from_centerline_with(&flat, &rule).expect("bowline path");
    let cum = g.centerline.cumulative().to_vec();
    let pts = g.centerline.points().to_vec();
    let half = 0.004;
    pts.iter()
        .zip(cum)
        .map(|(p, s)| {
            let mut z = 0.006;
            for q in &g.passages {
                let u = (s - q.arc_length) / half;
                if u.abs() < 1.0 {
                    let bump = 0.004 * 0.5 * (1.0 + (PI * u).cos());
                    z += if q.over { bump } else { -bump };
                }
            }
            P3::new(p.x, p.y, z)
        })
        .collect()
}
