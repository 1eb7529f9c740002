//! The reality gap: each trial's physical world is drawn around the preset, and its camera
//! around the nominal one, while the planner predicts with the preset and sees through the
//! nominal calibration. A program that ties only when the world is exactly what the planner
//! believes has not been shown to tie.
//!
//! Ranges (uniform; multipliers of the preset unless stated):
//! rope–table and rope–rope friction ×0.7–1.3 (each drawn apart), bending stiffness ×0.5–2
//! (drawn on a log scale), mass per length ×0.8–1.2, diameter ×0.92–1.08, camera position
//! ±4 mm across the table and ±1.5 cm in height, focal length ×0.99–1.01, sensor noise
//! 2–6 levels (8-bit).

use super::RopeSpec;
use crate::camera::Camera;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// One draw of the physical world.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhysicalDraw {
    pub friction_table: f64,
    pub friction_self: f64,
    pub bending_stiffness: f64,
    pub mass: f64,
    pub diameter: f64,
    /// Camera offset from the nominal (m): x, y, height.
    pub camera_offset_m: [f64; 3],
    pub focal_scale: f64,
    pub image_noise_sigma: f64,
}

impl PhysicalDraw {
    /// The draw for a trial seed (its own stream, apart from the starting state's).
    pub fn draw(seed: u64) -> PhysicalDraw {
        let mut r = ChaCha8Rng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
        PhysicalDraw {
            friction_table: r.random_range(0.7..1.3),
            friction_self: r.random_range(0.7..1.3),
            bending_stiffness: 2f64.powf(r.random_range(-1.0..1.0)),
            mass: r.random_range(0.8..1.2),
            diameter: r.random_range(0.92..1.08),
            camera_offset_m: [
                r.random_range(-0.004..0.004),
                r.random_range(-0.004..0.004),
                r.random_range(-0.015..0.015),
            ],
            focal_scale: r.random_range(0.99..1.01),
            image_noise_sigma: r.random_range(2.0..6.0),
        }
    }

    /// The preset as this world has it.
    pub fn apply_to(&self, spec: &RopeSpec) -> RopeSpec {
        RopeSpec {
            friction_table: spec.friction_table * self.friction_table,
            friction_self: spec.friction_self * self.friction_self,
            bending_stiffness: spec.bending_stiffness * self.bending_stiffness,
            mass: spec.mass * self.mass,
            diameter: spec.diameter * self.diameter,
            ..spec.clone()
        }
    }

    /// The camera as this world has it.
    pub fn camera(&self, nominal: &Camera) -> Camera {
        let mut c = nominal.clone();
        for (p, d) in c.position.iter_mut().zip(self.camera_offset_m) {
            *p += d;
        }
        c.fx *= self.focal_scale;
        c.fy *= self.focal_scale;
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_differ_by_seed_stay_in_range_and_repeat() {
        let a = PhysicalDraw::draw(1);
        assert_eq!(a, PhysicalDraw::draw(1));
        assert_ne!(a, PhysicalDraw::draw(2));
        for s in 0..200 {
            let d = PhysicalDraw::draw(s);
            assert!((0.7..1.3).contains(&d.friction_table));
            assert!((0.5..2.0).contains(&d.bending_stiffness));
            assert!(d.camera_offset_m[2].abs() <= 0.015);
            let spec = d.apply_to(&RopeSpec::preset("nylon-6mm").unwrap());
            spec.validate().unwrap();
        }
    }
}
