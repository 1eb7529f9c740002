//! Rope presets: the paper's two nylon ropes (1/4 inch and 1/2 inch), one much stiffer and one
//! much softer rope, and the benchmark rope of issue 4.
//!
//! Bending stiffness is the rod's EI (N·m²). Braided ropes are far softer than a solid rod of the
//! same diameter because the strands slide, and they keep the shape they are laid in: the inner
//! friction that lets the strands slide also holds them. An elastic rod with the small-bend
//! stiffness reported for braided nylon (10⁻⁴–10⁻³ N·m² at 6–12 mm) springs open on the table:
//! its bending force beats table friction along bends tighter than about (EI / μρg)^⅓, 13 cm for
//! the 6 mm nylon at 2·10⁻⁴. The values here are a tenth of those (6 cm for that rope): the
//! stiffness of the large, slow bends of rope handling. (Until the bending solve was made exact,
//! its unconverged Gauss–Seidel sweeps softened the old, ten times larger values by about as
//! much.) They scale roughly with d⁴ between the two nylons.

use super::SimError;
use serde::{Deserialize, Serialize};

/// The physical description of a rope.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RopeSpec {
    /// Preset name (or "custom").
    pub name: String,
    /// Total length (m).
    pub length: f64,
    /// Diameter (m).
    pub diameter: f64,
    /// Total mass (kg).
    pub mass: f64,
    /// Bending stiffness EI (N·m²).
    pub bending_stiffness: f64,
    /// Coulomb friction coefficient against the table.
    pub friction_table: f64,
    /// Coulomb friction coefficient rope on rope.
    pub friction_self: f64,
    /// Air damping (1/s): velocity decays as exp(−c·t) when nothing else acts.
    pub damping: f64,
    /// Internal damping (1/s) of relative motion of neighbouring particles; it stands in for the
    /// rope's inner friction, which makes real rope settle rather than ring.
    pub internal_damping: f64,
    /// Base colour for the renderer (sRGB).
    pub colour: [u8; 3],
}

/// The shortest rope `with_length` cuts (m).
pub const MIN_LENGTH_M: f64 = 0.2;
/// The longest (m): more would lie in coils over the whole table.
pub const MAX_LENGTH_M: f64 = 2.0;

/// Names of the built-in presets, in the order `knotwork render --help` lists them.
pub const PRESET_NAMES: [&str; 5] = ["nylon-6mm", "nylon-12mm", "stiff-8mm", "soft-5mm", "bench"];

impl RopeSpec {
    /// A built-in preset by name; an unknown name is an error listing the known ones.
    pub fn preset(name: &str) -> Result<RopeSpec, SimError> {
        let base = |name: &str, diameter: f64, mass: f64, ei: f64, mu: f64, colour| RopeSpec {
            name: name.to_string(),
            length: 1.0,
            diameter,
            mass,
            bending_stiffness: ei,
            friction_table: mu,
            friction_self: mu,
            damping: 0.3,
            internal_damping: 15.0,
            colour,
        };
        Ok(match name {
            // 1/4 inch braided nylon, about 25 g/m.
            "nylon-6mm" => base(name, 0.00635, 0.025, 2.0e-5, 0.35, [236, 232, 218]),
            // 1/2 inch braided nylon, about 95 g/m.
            "nylon-12mm" => base(name, 0.0127, 0.095, 3.0e-4, 0.35, [230, 224, 200]),
            // A stiff polypropylene-jacketed cord: bends ~100x harder than the 6 mm nylon.
            "stiff-8mm" => base(name, 0.008, 0.045, 3.0e-3, 0.25, [60, 110, 205]),
            // A limp cotton cord: ~40x softer than the 6 mm nylon and grippier.
            "soft-5mm" => base(name, 0.005, 0.018, 5.0e-7, 0.6, [200, 60, 50]),
            // The benchmark rope of issue 4: 1.0 m, 1 cm, 80 g.
            "bench" => base(name, 0.01, 0.08, 1.0e-4, 0.4, [235, 225, 160]),
            _ => {
                return Err(SimError::UnknownPreset {
                    name: name.to_string(),
                    known: PRESET_NAMES.join(", "),
                });
            }
        })
    }

    /// Checks that every quantity is finite and positive where it must be.
    /// The same rope cut to `length` (m): the same mass per metre, so the same rope, only more
    /// or less of it. Refused where the length is not a rope this cell can lay out.
    pub fn with_length(&self, length: f64) -> Result<RopeSpec, SimError> {
        if !(length.is_finite() && (MIN_LENGTH_M..=MAX_LENGTH_M).contains(&length)) {
            return Err(SimError::InvalidSpec(format!(
                "a rope length of {length} m: give one from {MIN_LENGTH_M} to {MAX_LENGTH_M} m (the table in view is 0.88 m across)"
            )));
        }
        let spec = RopeSpec {
            length,
            mass: self.mass * length / self.length,
            ..self.clone()
        };
        spec.validate()?;
        Ok(spec)
    }

    pub fn validate(&self) -> Result<(), SimError> {
        let positive = [
            ("length", self.length),
            ("diameter", self.diameter),
            ("mass", self.mass),
        ];
        for (what, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(SimError::InvalidSpec(format!(
                    "{what} must be positive, got {v}"
                )));
            }
        }
        let non_negative = [
            ("bending_stiffness", self.bending_stiffness),
            ("friction_table", self.friction_table),
            ("friction_self", self.friction_self),
            ("damping", self.damping),
            ("internal_damping", self.internal_damping),
        ];
        for (what, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::InvalidSpec(format!(
                    "{what} must be finite and not negative, got {v}"
                )));
            }
        }
        if self.diameter * 4.0 > self.length {
            return Err(SimError::InvalidSpec(format!(
                "a rope {} m long and {} m thick is not a rope",
                self.length, self.diameter
            )));
        }
        Ok(())
    }

    /// The default number of segments: about one segment per diameter, but never shorter
    /// than 1 cm (cost) nor fewer than 40 segments (shape).
    pub fn default_segments(&self) -> usize {
        let seg = self.diameter.max(0.01);
        ((self.length / seg).round() as usize).clamp(40, 400)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_is_valid_and_the_nylons_match_the_paper() {
        for name in PRESET_NAMES {
            let spec = RopeSpec::preset(name).unwrap();
            spec.validate().unwrap();
        }
        let quarter = RopeSpec::preset("nylon-6mm").unwrap();
        let half = RopeSpec::preset("nylon-12mm").unwrap();
        assert!((quarter.diameter - 0.25 * 0.0254).abs() < 1e-6);
        assert!((half.diameter - 0.5 * 0.0254).abs() < 1e-6);
        let stiff = RopeSpec::preset("stiff-8mm").unwrap();
        let soft = RopeSpec::preset("soft-5mm").unwrap();
        assert!(stiff.bending_stiffness >= 50.0 * quarter.bending_stiffness);
        assert!(soft.bending_stiffness * 20.0 <= quarter.bending_stiffness);
        assert_eq!(RopeSpec::preset("bench").unwrap().default_segments(), 100);
    }

    #[test]
    fn a_rope_cut_longer_keeps_its_mass_per_metre_and_a_bad_length_is_refused() {
        let six = RopeSpec::preset("nylon-6mm").unwrap();
        let long = six.with_length(1.3).unwrap();
        assert_eq!(long.length, 1.3);
        assert!((long.mass / long.length - six.mass / six.length).abs() < 1e-12);
        assert_eq!(long.diameter, six.diameter);
        assert_eq!(long.bending_stiffness, six.bending_stiffness);
        for bad in [0.0, -1.0, 0.1, 2.5, f64::NAN, f64::INFINITY] {
            let e = six.with_length(bad).unwrap_err().to_string();
            assert!(e.contains("give one from 0.2 to 2 m"), "{bad}: {e}");
        }
    }

    #[test]
    fn an_unknown_preset_lists_the_known_ones() {
        let e = RopeSpec::preset("hemp").unwrap_err().to_string();
        assert!(
            e.contains("hemp") && e.contains("nylon-6mm") && e.contains("soft-5mm"),
            "{e}"
        );
    }
}
