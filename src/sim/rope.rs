//! The rod: N capsule segments between N + 1 particles, solved by XPBD with small substeps.
//!
//! Why XPBD ("small steps", Macklin et al. 2019): a rope is almost inextensible, and a stiff
//! spring would force a tiny explicit step; position projection makes the length constraint
//! exact-or-nearly at any step, and many substeps with few iterations converge a long chain
//! better than few substeps with many iterations. The same small substeps are what the contact
//! needs anyway (no point may move more than a quarter diameter per substep).
//!
//! - Stretch: a hard distance constraint per segment, solved for the whole chain at once
//!   (a tridiagonal Newton step, see [`Rope::solve_stretch_direct`]).
//! - Bending: per interior particle the vector constraint `C = x(i−1) − 2x(i) + x(i+1)` with
//!   XPBD compliance `α = l³ / EI`: its energy `|C|²/(2α)` is the discrete form of
//!   `EI κ² / 2` per unit length, so bending stiffness is physical and independent of the
//!   substep. It is isotropic: the rope is round, so twist about its own axis carries no
//!   shape and is not modelled (held rope still turns with the gripper, "trails and twists").
//! - Damping: air damping on every particle plus internal damping of relative velocity
//!   between neighbours (inner friction of the braid), both per substep.

use super::RopeSpec;
use super::contact::V3;
use crate::geometry::{P3, Polyline};

/// The rope state, in flat arrays (index 0 is the standing end).
#[derive(Clone, Debug)]
pub struct Rope {
    pub spec: RopeSpec,
    /// Rest length of each segment (m).
    pub rest: f64,
    /// Particle positions (m), table frame.
    pub x: Vec<V3>,
    /// Positions at the start of the current substep.
    pub x_prev: Vec<V3>,
    /// Velocities (m/s).
    pub v: Vec<V3>,
    /// Inverse mass per particle; 0 for particles held by the gripper or pinned.
    pub w: Vec<f64>,
    /// Inverse mass of a free particle.
    pub w_free: f64,
    bend_lambda: Vec<V3>,
    scratch: Vec<V3>,
    // Workspace of the direct chain solve.
    dirs: Vec<V3>,
    diag: Vec<f64>,
    upper: Vec<f64>,
    rhs: Vec<f64>,
}

impl Rope {
    /// A rope of `segments` segments laid along `path` (resampled by arc length; if the path is
    /// shorter than the rope, the rest continues straight along its last direction).
    pub fn along(spec: RopeSpec, path: &[P3], segments: usize) -> Rope {
        let n = segments.max(2);
        let rest = spec.length / n as f64;
        let line = Polyline::new(path.iter().copied());
        let total = line.length();
        let pts = line.points();
        let last_dir = if pts.len() >= 2 {
            let d = pts[pts.len() - 1] - pts[pts.len() - 2];
            d / d.norm().max(1e-12)
        } else {
            nalgebra::Vector3::x()
        };
        let x: Vec<V3> = (0..=n)
            .map(|k| {
                let s = k as f64 * rest;
                if pts.is_empty() {
                    V3::new(s, 0.0, 0.0)
                } else if s <= total {
                    line.at_arc_length(s).point.coords
                } else {
                    pts[pts.len() - 1].coords + last_dir * (s - total)
                }
            })
            .collect();
        let w_free = (n + 1) as f64 / spec.mass;
        Rope {
            rest,
            x_prev: x.clone(),
            v: vec![V3::zeros(); n + 1],
            w: vec![w_free; n + 1],
            w_free,
            bend_lambda: vec![V3::zeros(); n + 1],
            scratch: vec![V3::zeros(); n + 1],
            dirs: vec![V3::zeros(); n],
            diag: vec![0.0; n],
            upper: vec![0.0; n],
            rhs: vec![0.0; n],
            x,
            spec,
        }
    }

    /// Number of segments.
    pub fn segments(&self) -> usize {
        self.x.len() - 1
    }

    /// The centreline, standing end first.
    pub fn centerline(&self) -> Vec<P3> {
        self.x.iter().map(|p| P3::from(*p)).collect()
    }

    /// Worst segment strain `(|e| − l) / l` (positive = stretched).
    pub fn max_stretch(&self) -> f64 {
        let l = self.rest;
        self.x
            .windows(2)
            .map(|e| ((e[1] - e[0]).norm() - l) / l)
            .fold(0.0, f64::max)
    }

    /// Total length of the centreline (m).
    pub fn current_length(&self) -> f64 {
        self.x.windows(2).map(|e| (e[1] - e[0]).norm()).sum()
    }

    pub(crate) fn reset_lambdas(&mut self) {
        self.bend_lambda.iter_mut().for_each(|l| *l = V3::zeros());
    }

    /// All length constraints at once: one Newton step of the chain's constraint system.
    ///
    /// For a chain, `J W Jᵀ` is tridiagonal (segment i couples only to i ± 1 through their
    /// shared particle), so the step is an O(N) Thomas solve — the "direct solver for rods"
    /// idea. Gauss–Seidel sweeps would need O(N) sweeps to carry a pull from one end of a
    /// 100-segment rope to the other; this makes the rope inextensible in one or two steps.
    pub(crate) fn solve_stretch_direct(&mut self) {
        let n = self.segments();
        let l = self.rest;
        for i in 0..n {
            let e = self.x[i + 1] - self.x[i];
            let len = e.norm();
            self.dirs[i] = if len > 1e-12 { e / len } else { V3::zeros() };
            self.rhs[i] = -(len - l);
        }
        for i in 0..n {
            let d = self.w[i] + self.w[i + 1];
            self.diag[i] = d;
            self.upper[i] = if i + 1 < n {
                -self.w[i + 1] * self.dirs[i].dot(&self.dirs[i + 1])
            } else {
                0.0
            };
        }
        // Rows of segments with both ends kinematic carry no unknown: identity rows.
        for i in 0..n {
            if self.diag[i] <= 0.0 {
                self.diag[i] = 1.0;
                self.rhs[i] = 0.0;
                self.upper[i] = 0.0;
                if i > 0 {
                    self.upper[i - 1] = 0.0;
                }
            }
        }
        // Thomas algorithm (symmetric: lower[i] = upper[i - 1]); forward elimination.
        for i in 1..n {
            let lo = self.upper[i - 1];
            if lo == 0.0 {
                continue;
            }
            let m = lo / self.diag[i - 1];
            self.diag[i] -= m * self.upper[i - 1];
            self.rhs[i] -= m * self.rhs[i - 1];
        }
        // Back substitution into rhs (now the multipliers).
        for i in (0..n).rev() {
            let mut v = self.rhs[i];
            if i + 1 < n {
                v -= self.upper[i] * self.rhs[i + 1];
            }
            self.rhs[i] = v / self.diag[i];
        }
        // An infeasible system (rope pulled taut between two held points) has no solution;
        // bound the step so it stays bounded instead of diverging.
        let cap = 0.25 * l;
        for r in &mut self.rhs {
            *r = r.clamp(-cap, cap);
        }
        for i in 0..=n {
            let mut dx = V3::zeros();
            if i < n {
                dx -= self.dirs[i] * self.rhs[i];
            }
            if i > 0 {
                dx += self.dirs[i - 1] * self.rhs[i - 1];
            }
            self.x[i] += dx * self.w[i];
        }
    }

    /// One sweep of the XPBD bending constraints with compliance `alpha_tilde = α / h²`.
    pub(crate) fn solve_bend(&mut self, alpha_tilde: f64) {
        let n = self.segments();
        for i in 1..n {
            let (w0, w1, w2) = (self.w[i - 1], self.w[i], self.w[i + 1]);
            let ws = w0 + 4.0 * w1 + w2;
            if ws <= 0.0 {
                continue;
            }
            let c = self.x[i - 1] - self.x[i] * 2.0 + self.x[i + 1];
            let dl = (-c - self.bend_lambda[i] * alpha_tilde) / (ws + alpha_tilde);
            self.bend_lambda[i] += dl;
            self.x[i - 1] += dl * w0;
            self.x[i] -= dl * (2.0 * w1);
            self.x[i + 1] += dl * w2;
        }
    }

    /// Velocities from the substep's displacement, then air and internal damping.
    pub(crate) fn update_velocities(&mut self, h: f64) {
        let inv_h = 1.0 / h;
        let air = (-self.spec.damping * h).exp();
        for i in 0..self.x.len() {
            self.v[i] = (self.x[i] - self.x_prev[i]) * inv_h;
        }
        let k = (self.spec.internal_damping * h).min(0.25);
        if k > 0.0 {
            let n = self.x.len();
            self.scratch.copy_from_slice(&self.v);
            for i in 0..n {
                if self.w[i] <= 0.0 {
                    continue;
                }
                let mut lap = V3::zeros();
                if i > 0 {
                    lap += self.scratch[i - 1] - self.scratch[i];
                }
                if i + 1 < n {
                    lap += self.scratch[i + 1] - self.scratch[i];
                }
                self.v[i] += lap * k;
            }
        }
        for (v, w) in self.v.iter_mut().zip(&self.w) {
            if *w > 0.0 {
                *v *= air;
            }
        }
    }
}
