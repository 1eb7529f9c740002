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
    /// Impulses (mass × displacement, N·s²) on kinematic particles (w = 0: held, pinned,
    /// stuck) during the current substep from what no free particle can absorb: rope contact,
    /// and segments between two kinematic particles whose length the substep's motion changed.
    /// Over h², a force.
    pub(crate) react: Vec<V3>,
    pub(crate) bend_lambda: Vec<V3>,
    scratch: Vec<V3>,
    // Workspace of the direct bending solve (banded LDLᵀ).
    bend_d: Vec<f64>,
    bend_l1: Vec<f64>,
    bend_l2: Vec<f64>,
    bend_rhs: Vec<V3>,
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
            react: vec![V3::zeros(); n + 1],
            scratch: vec![V3::zeros(); n + 1],
            bend_d: vec![0.0; n + 1],
            bend_l1: vec![0.0; n + 1],
            bend_l2: vec![0.0; n + 1],
            bend_rhs: vec![V3::zeros(); n + 1],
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
        self.react.iter_mut().for_each(|l| *l = V3::zeros());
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
        // A whisker of compliance keeps the pivots positive where a free particle sits in a
        // straight line between two kinematic ones (the two rows are then parallel).
        let eps = 1e-9 * self.w_free;
        for i in 0..n {
            let d = self.w[i] + self.w[i + 1];
            self.diag[i] = if d > 0.0 { d + eps } else { 0.0 };
            self.upper[i] = if i + 1 < n {
                -self.w[i + 1] * self.dirs[i].dot(&self.dirs[i + 1])
            } else {
                0.0
            };
        }
        // Rows of segments with both ends kinematic carry no unknown: identity rows. What this
        // substep's motion did to their length (a held point pulling on a stuck one) nothing
        // can correct: it is a load on both ends, the impulse that would correct it were one
        // end free.
        for i in 0..n {
            if self.diag[i] <= 0.0 {
                let len = l - self.rhs[i];
                let dc = len - (self.x_prev[i + 1] - self.x_prev[i]).norm();
                let lam = -dc / self.w_free;
                self.react[i] -= self.dirs[i] * lam;
                self.react[i + 1] += self.dirs[i] * lam;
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
        // (Multipliers are mass × length; a pull on a long chain moves the whole chain's mass,
        // so the bound is a quarter segment for the whole rope's mass.)
        let cap = 0.25 * l * (n + 1) as f64 / self.w_free;
        for r in &mut self.rhs {
            *r = if r.is_finite() {
                r.clamp(-cap, cap)
            } else {
                0.0
            };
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

    /// All bending constraints at once, with compliance `alpha_tilde = α / h²`.
    ///
    /// `C_k = x(k−1) − 2x(k) + x(k+1)` is linear in the positions, so its gradient is the
    /// constant stencil (1, −2, 1) and the XPBD system `(J W Jᵀ + α̃) Δλ = −C − α̃ λ` is one
    /// pentadiagonal, symmetric positive definite matrix shared by the x, y and z components:
    /// a banded LDLᵀ solves it exactly in O(N). (A Gauss–Seidel sweep over a bend that is stiff
    /// for the substep, α̃ ≪ w, carries each correction along the sweep direction; with few
    /// iterations that bias pumped a travelling wave into a tight bend until it whipped.)
    pub(crate) fn solve_bend_direct(&mut self, alpha_tilde: f64) {
        let n = self.segments();
        if n < 2 {
            return;
        }
        // Rows r = 0..m for the constraints at interior particles k = r + 1.
        let m = n - 1;
        let w = &self.w;
        let (d, l1, l2, b) = (
            &mut self.bend_d,
            &mut self.bend_l1,
            &mut self.bend_l2,
            &mut self.bend_rhs,
        );
        for r in 0..m {
            let k = r + 1;
            let c = self.x[k - 1] - self.x[k] * 2.0 + self.x[k + 1];
            b[r] = -c - self.bend_lambda[k] * alpha_tilde;
            // A(r, r), A(r, r+1), A(r, r+2).
            let a = w[k - 1] + 4.0 * w[k] + w[k + 1] + alpha_tilde;
            let e = if r + 1 < m {
                -2.0 * (w[k] + w[k + 1])
            } else {
                0.0
            };
            let f = if r + 2 < m { w[k + 1] } else { 0.0 };
            let mut dr = a;
            let mut er = e;
            if r >= 1 {
                dr -= l1[r - 1] * l1[r - 1] * d[r - 1];
                er -= l1[r - 1] * l2[r - 1] * d[r - 1];
            }
            if r >= 2 {
                dr -= l2[r - 2] * l2[r - 2] * d[r - 2];
            }
            d[r] = dr;
            l1[r] = er / dr;
            l2[r] = f / dr;
        }
        // Forward substitution, diagonal, backward substitution (in place in b).
        for r in 0..m {
            let mut y = b[r];
            if r >= 1 {
                y -= b[r - 1] * l1[r - 1];
            }
            if r >= 2 {
                y -= b[r - 2] * l2[r - 2];
            }
            b[r] = y;
        }
        for r in 0..m {
            b[r] /= d[r];
        }
        for r in (0..m).rev() {
            let mut z = b[r];
            if r + 1 < m {
                z -= b[r + 1] * l1[r];
            }
            if r + 2 < m {
                z -= b[r + 2] * l2[r];
            }
            b[r] = z;
        }
        for (r, &dl) in b.iter().enumerate().take(m) {
            let k = r + 1;
            self.bend_lambda[k] += dl;
            self.x[k - 1] += dl * w[k - 1];
            self.x[k] -= dl * (2.0 * w[k]);
            self.x[k + 1] += dl * w[k + 1];
        }
    }

    /// One sweep of the XPBD bending constraints with compliance `alpha_tilde = α / h²` (the
    /// Gauss–Seidel form the direct solve replaces; kept as its reference in the tests).
    #[cfg(test)]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_direct_bending_solve_is_the_converged_gauss_seidel_one() {
        let spec = RopeSpec::preset("bench").unwrap();
        let path: Vec<P3> = (0..=40)
            .map(|i| {
                let t = i as f64 / 40.0;
                P3::new(t * 0.5, 0.1 * (7.0 * t).sin(), 0.02 * (11.0 * t).cos())
            })
            .collect();
        let mut a = Rope::along(spec, &path, 30);
        a.w[0] = 0.0;
        a.w[12] = 0.0;
        a.w[13] = 0.0;
        let mut b = a.clone();
        for alpha_tilde in [0.1 * a.w_free, 10.0 * a.w_free] {
            a.reset_lambdas();
            b.reset_lambdas();
            let (mut xa, mut xb) = (a.clone(), b.clone());
            xa.solve_bend_direct(alpha_tilde);
            for _ in 0..20_000 {
                xb.solve_bend(alpha_tilde);
            }
            let worst =
                xa.x.iter()
                    .zip(&xb.x)
                    .map(|(p, q)| (p - q).norm())
                    .fold(0.0, f64::max);
            assert!(worst < 1e-9, "alpha~ {alpha_tilde}: {worst}");
            let moved =
                xa.x.iter()
                    .zip(&a.x)
                    .map(|(p, q)| (p - q).norm())
                    .fold(0.0, f64::max);
            assert!(moved > 1e-4, "{moved}");
        }
    }
}
