//! Rope–rope contact: segment distance, a hashed uniform grid for candidate pairs, the contact
//! projection and the pass-through guard.
//!
//! The rope is a chain of capsules (radius r = d/2). Two capsules that are not neighbours in the
//! chain touch when their axes come closer than d. Every substep the grid is rebuilt from the
//! segment midpoints (cell = segment length + 1.5 d, so any two capsules that can touch within a
//! substep sit in the same or a neighbouring cell); the candidate list carries, for each pair,
//! which side of the other each segment was on at the start of the substep.
//!
//! That side is what makes the contact robust for a thin rope: for two segments that cross (seen
//! along their common normal) the sign of the triple product `V = (a0 − b0) · (da × db)` says
//! which one is "over". If a predicted step would flip it, the projection pushes the segments back
//! to the side they came from instead of out along the (now wrong) current normal. At the end of
//! the substep the guard recomputes the sign; a pair that still flipped has passed through and is
//! counted. With substeps of at most a quarter diameter of motion that count stays 0.

use nalgebra::Vector3;

pub type V3 = Vector3<f64>;

/// Parameters `(s, t)` in [0, 1] of the closest points of segments `p0p1` and `q0q1`
/// (Ericson, Real-Time Collision Detection, 5.1.9).
pub fn closest_params(p0: &V3, p1: &V3, q0: &V3, q1: &V3) -> (f64, f64) {
    let d1 = p1 - p0;
    let d2 = q1 - q0;
    let r = p0 - q0;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    let eps = 1e-18;
    if a <= eps && e <= eps {
        return (0.0, 0.0);
    }
    if a <= eps {
        return (0.0, (f / e).clamp(0.0, 1.0));
    }
    let c = d1.dot(&r);
    if e <= eps {
        return ((-c / a).clamp(0.0, 1.0), 0.0);
    }
    let b = d1.dot(&d2);
    let denom = a * e - b * b;
    let mut s = if denom > eps * a * e {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (s, t)
}

/// Distance between segments `p0p1` and `q0q1`.
pub fn segment_distance(p0: &V3, p1: &V3, q0: &V3, q1: &V3) -> f64 {
    let (s, t) = closest_params(p0, p1, q0, q1);
    ((p0 + (p1 - p0) * s) - (q0 + (q1 - q0) * t)).norm()
}

/// How two segments cross, seen along their common normal: `Some(sign of V)` when the infinite
/// lines' closest points lie within (a little beyond) both segments, the segments are far
/// from parallel, and the lines are closer than `near`; `None` otherwise (side undefined).
pub fn crossing_side(p0: &V3, p1: &V3, q0: &V3, q1: &V3, near: f64) -> Option<i8> {
    let da = p1 - p0;
    let db = q1 - q0;
    let cr = da.cross(&db);
    let cn2 = cr.norm_squared();
    let a = da.norm_squared();
    let e = db.norm_squared();
    // sin² of the angle between the segments ≥ sin²(12°).
    if cn2 < 0.043 * a * e || cn2 <= 1e-24 {
        return None;
    }
    let r = p0 - q0;
    let b = da.dot(&db);
    let c = da.dot(&r);
    let f = db.dot(&r);
    let denom = a * e - b * b;
    let s = (b * f - c * e) / denom;
    let t = (a * f - b * c) / denom;
    let tol = 0.15;
    if !(-tol..=1.0 + tol).contains(&s) || !(-tol..=1.0 + tol).contains(&t) {
        return None;
    }
    // V = (a0 − b0)·(da × db); the line distance is |V| / |da × db|.
    let v = r.dot(&cr);
    if v * v > near * near * cn2 {
        return None;
    }
    Some(if v >= 0.0 { 1 } else { -1 })
}

/// A candidate contact: segments `a < b` (segment i joins particles i and i+1) and the side
/// they were on at the start of the substep (0 = undefined).
#[derive(Clone, Copy, Debug)]
pub struct Pair {
    pub a: u32,
    pub b: u32,
    pub side: i8,
}

/// A hashed uniform grid over segment midpoints, rebuilt every substep without allocating.
#[derive(Clone, Debug, Default)]
pub struct Grid {
    cell: f64,
    mask: usize,
    counts: Vec<u32>,
    starts: Vec<u32>,
    items: Vec<u32>,
    keys: Vec<u32>,
    mids: Vec<V3>,
    mark: Vec<u32>,
    pub pairs: Vec<Pair>,
}

fn hash(ix: i32, iy: i32, iz: i32) -> u32 {
    (ix as u32).wrapping_mul(73_856_093)
        ^ (iy as u32).wrapping_mul(19_349_663)
        ^ (iz as u32).wrapping_mul(83_492_791)
}

impl Grid {
    /// Collects every pair of segments at least `min_gap` apart in the chain whose midpoints
    /// are within `reach` (= segment length + diameter + margin) at positions `x`, recording
    /// their side at positions `x_side` (the start of the substep).
    pub fn gather(&mut self, x: &[V3], x_side: &[V3], min_gap: usize, reach: f64, near: f64) {
        let n = x.len().saturating_sub(1);
        self.pairs.clear();
        if n < 2 {
            return;
        }
        let buckets = (2 * n).next_power_of_two().max(64);
        if self.counts.len() != buckets {
            self.counts = vec![0; buckets];
            self.starts = vec![0; buckets + 1];
            self.mask = buckets - 1;
        }
        self.cell = reach;
        self.items.resize(n, 0);
        self.keys.resize(n, 0);
        self.mids.resize(n, V3::zeros());
        self.mark.resize(n, u32::MAX);
        self.counts.iter_mut().for_each(|c| *c = 0);
        let inv = 1.0 / self.cell;
        let cell_of = |p: &V3| {
            (
                (p.x * inv).floor() as i32,
                (p.y * inv).floor() as i32,
                (p.z * inv).floor() as i32,
            )
        };
        for i in 0..n {
            let m = (x[i] + x[i + 1]) * 0.5;
            self.mids[i] = m;
            let (cx, cy, cz) = cell_of(&m);
            let k = hash(cx, cy, cz) as usize & self.mask;
            self.keys[i] = k as u32;
            self.counts[k] += 1;
        }
        let mut acc = 0u32;
        for k in 0..buckets {
            self.starts[k] = acc;
            acc += self.counts[k];
        }
        self.starts[buckets] = acc;
        // Fill (reusing counts as cursors).
        for k in 0..buckets {
            self.counts[k] = self.starts[k];
        }
        for i in 0..n {
            let k = self.keys[i] as usize;
            self.items[self.counts[k] as usize] = i as u32;
            self.counts[k] += 1;
        }
        self.mark.iter_mut().for_each(|m| *m = u32::MAX);
        let reach2 = reach * reach;
        for i in 0..n {
            let m = self.mids[i];
            let (cx, cy, cz) = cell_of(&m);
            for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let k = hash(cx + dx, cy + dy, cz + dz) as usize & self.mask;
                        for idx in self.starts[k]..self.starts[k + 1] {
                            let j = self.items[idx as usize] as usize;
                            if j < i + min_gap || self.mark[j] == i as u32 {
                                continue;
                            }
                            self.mark[j] = i as u32;
                            if (self.mids[j] - m).norm_squared() > reach2 {
                                continue;
                            }
                            let side = crossing_side(
                                &x_side[i],
                                &x_side[i + 1],
                                &x_side[j],
                                &x_side[j + 1],
                                near,
                            )
                            .unwrap_or(0);
                            self.pairs.push(Pair {
                                a: i as u32,
                                b: j as u32,
                                side,
                            });
                        }
                    }
                }
            }
        }
    }
}

/// Pushes the pair apart to distance `d` (one Gauss–Seidel projection of the non-penetration
/// constraint), weighting the four particles by inverse mass and barycentric share. Returns the
/// normal correction applied (m), which feeds the friction that follows.
///
/// The impulse on kinematic particles (w = 0: held, pinned, stuck to the table) is added to
/// `react`; when all four are kinematic the impulse they would need with inverse mass
/// `w_free` is recorded instead, so a rope pressed into a stuck one pushes it loose.
pub fn project_pair(
    x: &mut [V3],
    w: &[f64],
    p: &Pair,
    d: f64,
    react: &mut [V3],
    w_free: f64,
) -> Option<(f64, V3, f64, f64)> {
    let (i, j) = (p.a as usize, p.b as usize);
    let (p0, p1, q0, q1) = (x[i], x[i + 1], x[j], x[j + 1]);
    let (s, t) = closest_params(&p0, &p1, &q0, &q1);
    let pa = p0 + (p1 - p0) * s;
    let pb = q0 + (q1 - q0) * t;
    let diff = pa - pb;
    let dist2 = diff.norm_squared();
    let mut normal;
    let mut dist;
    if dist2 >= d * d {
        if p.side == 0 {
            return None;
        }
        // Far apart; but check that the prediction did not jump through (side flipped).
        match crossing_side(&p0, &p1, &q0, &q1, f64::INFINITY) {
            Some(sd) if sd != p.side => {}
            _ => return None,
        }
        normal = V3::zeros();
        dist = 0.0;
    } else {
        dist = dist2.sqrt();
        normal = if dist > 1e-12 {
            diff / dist
        } else {
            V3::zeros()
        };
    }
    if p.side != 0 {
        // Crossing pair: the separating direction is along ±(da × db), on the side they were.
        let cr = (p1 - p0).cross(&(q1 - q0));
        let cn = cr.norm();
        if cn > 1e-15 {
            let now = crossing_side(&p0, &p1, &q0, &q1, f64::INFINITY);
            if now.is_some_and(|sd| sd != p.side) || dist <= 1e-9 {
                normal = cr * (p.side as f64 / cn);
                dist = diff.dot(&normal);
            }
        }
    }
    if normal == V3::zeros() {
        return None;
    }
    let c = dist - d;
    if c >= 0.0 {
        return None;
    }
    let (a0, a1, b0, b1) = (1.0 - s, s, 1.0 - t, t);
    let wsum = a0 * a0 * w[i] + a1 * a1 * w[i + 1] + b0 * b0 * w[j] + b1 * b1 * w[j + 1];
    let shares = [(i, a0), (i + 1, a1), (j, -b0), (j + 1, -b1)];
    if wsum <= 0.0 {
        let wsum = (a0 * a0 + a1 * a1 + b0 * b0 + b1 * b1) * w_free;
        let lambda = -c / wsum;
        for (k, share) in shares {
            react[k] += normal * (share * lambda);
        }
        return None;
    }
    let mut lambda = -c / wsum;
    // A contact point next to a kinematic particle (the pin, a held or stuck one) with the
    // other segment kinematic too is a lever: separating the two by the overlap at the contact
    // point moves the segment's free end by the overlap over its share, metres when the contact
    // is at the pin (seen: a 2 m jump, then 29 % stretch). No particle moves more than twice
    // the overlap in one projection; what is left is undone over the following passes and
    // substeps, or stays as overlap next to the fixed point.
    let furthest = shares
        .iter()
        .filter(|(k, _)| w[*k] > 0.0)
        .map(|&(k, share)| (share * w[k] * lambda).abs())
        .fold(0.0, f64::max);
    let depth = -c;
    let scale = if furthest > MAX_CORRECTION_PER_OVERLAP * depth {
        MAX_CORRECTION_PER_OVERLAP * depth / furthest
    } else {
        1.0
    };
    lambda *= scale;
    for (k, share) in shares {
        if w[k] > 0.0 {
            x[k] += normal * (share * w[k] * lambda);
        } else {
            react[k] += normal * (share * lambda);
        }
    }
    Some((depth * scale, normal, s, t))
}

/// The most one contact projection moves a particle, in units of the pair's overlap (see
/// [`project_pair`]). Between free segments the largest move is the overlap itself (contact at
/// an end of one segment against a kinematic one), so this bounds only levers.
const MAX_CORRECTION_PER_OVERLAP: f64 = 2.0;

/// Coulomb friction between two contacting segments, at position level: the relative tangential
/// motion of the contact points during this substep is removed when it is smaller than
/// `mu · normal correction` (sticking) and reduced by that much otherwise (sliding).
#[allow(clippy::too_many_arguments)]
pub fn pair_friction(
    x: &mut [V3],
    x_prev: &[V3],
    w: &[f64],
    p: &Pair,
    depth: f64,
    normal: &V3,
    s: f64,
    t: f64,
    mu: f64,
) {
    let (i, j) = (p.a as usize, p.b as usize);
    let da = (x[i] - x_prev[i]) * (1.0 - s) + (x[i + 1] - x_prev[i + 1]) * s;
    let db = (x[j] - x_prev[j]) * (1.0 - t) + (x[j + 1] - x_prev[j + 1]) * t;
    let rel = da - db;
    let tang = rel - normal * rel.dot(normal);
    let tl = tang.norm();
    if tl <= 1e-15 {
        return;
    }
    let cut = if tl <= mu * depth {
        tang
    } else {
        tang * (mu * depth / tl)
    };
    let (a0, a1, b0, b1) = (1.0 - s, s, 1.0 - t, t);
    let wsum = a0 * a0 * w[i] + a1 * a1 * w[i + 1] + b0 * b0 * w[j] + b1 * b1 * w[j + 1];
    if wsum <= 0.0 {
        return;
    }
    let l = cut / wsum;
    x[i] -= l * (a0 * w[i]);
    x[i + 1] -= l * (a1 * w[i + 1]);
    x[j] += l * (b0 * w[j]);
    x[j + 1] += l * (b1 * w[j + 1]);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> V3 {
        V3::new(x, y, z)
    }

    #[test]
    fn a_contact_at_the_pin_never_throws_the_free_end_away() {
        // Segment 0 from the pinned particle 0 to free particle 1; segment 2 (particles 2, 3)
        // kinematic (stuck on the table) crossing it 0.5 mm from the pin, 3 mm too close.
        let d = 0.01;
        let mut x = vec![
            v(0.0, 0.0, 0.012),
            v(0.01, 0.0, 0.012),
            v(0.0005, -0.005, 0.005),
            v(0.0005, 0.005, 0.005),
        ];
        let w = [0.0, 1000.0, 0.0, 0.0];
        let before = x.clone();
        let mut react = vec![V3::zeros(); 4];
        let pair = Pair {
            a: 0,
            b: 2,
            side: 1,
        };
        let overlap = d - segment_distance(&x[0], &x[1], &x[2], &x[3]);
        assert!(overlap > 0.0029);
        let got = project_pair(&mut x, &w, &pair, d, &mut react, 1000.0);
        assert!(got.is_some());
        let moved = (x[1] - before[1]).norm();
        // Unbounded, the lever would move particle 1 by overlap / 0.05 = 6 cm.
        assert!(
            moved <= 2.0 * overlap + 1e-12,
            "moved {moved} for overlap {overlap}"
        );
        assert!(
            moved > 0.5 * overlap,
            "the contact must still push: moved {moved}"
        );
        assert_eq!(x[0], before[0]);
        // Between free segments the full overlap is undone in one projection.
        let mut x = vec![
            v(-0.01, 0.0, 0.008),
            v(0.01, 0.0, 0.008),
            v(0.0, -0.01, 0.0),
            v(0.0, 0.01, 0.0),
        ];
        let w = [1000.0; 4];
        project_pair(&mut x, &w, &pair, d, &mut react, 1000.0);
        let dist = segment_distance(&x[0], &x[1], &x[2], &x[3]);
        assert!((dist - d).abs() < 1e-9, "distance {dist}");
    }

    #[test]
    fn crossing_segments_are_their_height_apart_and_parallel_ones_their_offset() {
        let d = segment_distance(
            &v(-1.0, 0.0, 0.3),
            &v(1.0, 0.0, 0.3),
            &v(0.0, -1.0, 0.0),
            &v(0.0, 1.0, 0.0),
        );
        assert!((d - 0.3).abs() < 1e-12);
        let d = segment_distance(
            &v(0.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
            &v(0.0, 0.2, 0.0),
            &v(1.0, 0.2, 0.0),
        );
        assert!((d - 0.2).abs() < 1e-12);
        // End to end.
        let d = segment_distance(
            &v(0.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
            &v(1.5, 0.0, 0.0),
            &v(2.0, 0.0, 0.0),
        );
        assert!((d - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_side_of_a_crossing_flips_exactly_when_one_passes_through() {
        let (b0, b1) = (v(0.0, -1.0, 0.0), v(0.0, 1.0, 0.0));
        let above = crossing_side(&v(-1.0, 0.0, 0.01), &v(1.0, 0.0, 0.01), &b0, &b1, 0.1);
        let below = crossing_side(&v(-1.0, 0.0, -0.01), &v(1.0, 0.0, -0.01), &b0, &b1, 0.1);
        assert_eq!(above, Some(1));
        assert_eq!(below, Some(-1));
        // Beyond the segment's end the side is undefined.
        let off = crossing_side(&v(2.0, 0.0, 0.01), &v(4.0, 0.0, 0.01), &b0, &b1, 0.1);
        assert_eq!(off, None);
    }

    #[test]
    fn projection_separates_a_predicted_pass_through_back_to_its_side() {
        // a was above b (side +1), the prediction put it 2 mm below: it must come back above.
        let mut x = vec![
            v(-0.01, 0.0, -0.002),
            v(0.01, 0.0, -0.002),
            v(0.03, 0.0, -0.002),
            v(0.0, -0.01, 0.0),
            v(0.0, 0.01, 0.0),
        ];
        let w = vec![1.0; 5];
        let pair = Pair {
            a: 0,
            b: 3,
            side: 1,
        };
        let d = 0.006;
        let mut react = vec![V3::zeros(); 5];
        project_pair(&mut x, &w, &pair, d, &mut react, 1.0).expect("in contact");
        let za = (x[0].z + x[1].z) / 2.0;
        let zb = (x[3].z + x[4].z) / 2.0;
        assert!(za - zb > d - 1e-9, "{za} {zb}");
    }

    #[test]
    fn the_grid_finds_the_crossing_pair_and_skips_chain_neighbours() {
        // A chain along x, then back across it along y above.
        let mut x: Vec<V3> = (0..10).map(|i| v(i as f64 * 0.01, 0.0, 0.0)).collect();
        x.extend((0..6).map(|i| v(0.05, 0.03 - i as f64 * 0.012, 0.012)));
        let mut g = Grid::default();
        g.gather(&x, &x, 3, 0.01 + 0.015, 0.015);
        let crossing: Vec<_> = g
            .pairs
            .iter()
            .filter(|p| {
                segment_distance(
                    &x[p.a as usize],
                    &x[p.a as usize + 1],
                    &x[p.b as usize],
                    &x[p.b as usize + 1],
                ) < 0.013
            })
            .collect();
        assert!(crossing.iter().any(|p| p.side == -1 || p.side == 1));
        assert!(g.pairs.iter().all(|p| p.b >= p.a + 3));
    }
}
