//! Pixel ↔ table-plane calibration: a homography estimated from ≥ 4 point pairs by the
//! normalised direct linear transform (Hartley's normalisation, SVD with nalgebra), with its
//! reprojection residual reported; or the exact one of a known (simulated) camera.

use crate::camera::Camera;
use crate::geometry::P2;
use nalgebra::{DMatrix, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// A calibration of the table plane (z = 0) against the image.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// Table (x, y, 1) → pixel (u, v, 1).
    pub table_to_pixel: Matrix3<f64>,
    /// Pixel → table: the inverse.
    pub pixel_to_table: Matrix3<f64>,
    /// RMS reprojection error of the pairs it was estimated from, in pixels (0 when exact).
    pub residual_px: f64,
}

/// Why a calibration could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    #[error("a homography needs at least 4 point pairs; got {0}")]
    TooFewPairs(usize),
    #[error("the point pairs are degenerate (collinear or repeated); spread them over the table")]
    Degenerate,
}

/// One correspondence: a pixel and the table point (m) seen there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointPair {
    pub pixel: [f64; 2],
    pub table: [f64; 2],
}

impl Calibration {
    /// The exact calibration of a known camera.
    pub fn from_camera(camera: &Camera) -> Calibration {
        let h = camera.table_to_pixel_homography();
        Calibration {
            table_to_pixel: h,
            pixel_to_table: h.try_inverse().unwrap_or_else(Matrix3::identity),
            residual_px: 0.0,
        }
    }

    /// Estimates the homography from point pairs (normalised DLT).
    pub fn from_pairs(pairs: &[PointPair]) -> Result<Calibration, CalibrationError> {
        if pairs.len() < 4 {
            return Err(CalibrationError::TooFewPairs(pairs.len()));
        }
        let table: Vec<P2> = pairs
            .iter()
            .map(|p| P2::new(p.table[0], p.table[1]))
            .collect();
        let pix: Vec<P2> = pairs
            .iter()
            .map(|p| P2::new(p.pixel[0], p.pixel[1]))
            .collect();
        let tn = normaliser(&table).ok_or(CalibrationError::Degenerate)?;
        let pn = normaliser(&pix).ok_or(CalibrationError::Degenerate)?;
        let n = pairs.len();
        let mut a = DMatrix::<f64>::zeros(2 * n.max(5), 9);
        for (i, (t, p)) in table.iter().zip(&pix).enumerate() {
            let x = apply(&tn, t);
            let u = apply(&pn, p);
            let (x0, y0, u0, v0) = (x.x, x.y, u.x, u.y);
            a.row_mut(2 * i).copy_from_slice(&[
                -x0,
                -y0,
                -1.0,
                0.0,
                0.0,
                0.0,
                u0 * x0,
                u0 * y0,
                u0,
            ]);
            a.row_mut(2 * i + 1).copy_from_slice(&[
                0.0,
                0.0,
                0.0,
                -x0,
                -y0,
                -1.0,
                v0 * x0,
                v0 * y0,
                v0,
            ]);
        }
        // With exactly 4 pairs, zero rows pad A to 10 × 9 so the SVD yields a full V.
        let svd = a.svd(false, true);
        let vt = svd.v_t.ok_or(CalibrationError::Degenerate)?;
        let (k, _) = svd
            .singular_values
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .ok_or(CalibrationError::Degenerate)?;
        let h = vt.row(k);
        let hn = Matrix3::new(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8]);
        let pn_inv = pn.try_inverse().ok_or(CalibrationError::Degenerate)?;
        let mut hm = pn_inv * hn * tn;
        if hm[(2, 2)].abs() > 1e-15 {
            hm /= hm[(2, 2)];
        }
        let inv = hm.try_inverse().ok_or(CalibrationError::Degenerate)?;
        let mut cal = Calibration {
            table_to_pixel: hm,
            pixel_to_table: inv,
            residual_px: 0.0,
        };
        let mut sq = 0.0;
        for (t, p) in table.iter().zip(&pix) {
            let q = cal.to_pixel(*t);
            if !(q.x.is_finite() && q.y.is_finite()) {
                return Err(CalibrationError::Degenerate);
            }
            sq += (q - p).norm_squared();
        }
        cal.residual_px = (sq / n as f64).sqrt();
        Ok(cal)
    }

    /// Pixel → table plane (m).
    pub fn to_table(&self, px: P2) -> P2 {
        apply(&self.pixel_to_table, &px)
    }

    /// Table plane (m) → pixel.
    pub fn to_pixel(&self, t: P2) -> P2 {
        apply(&self.table_to_pixel, &t)
    }
}

fn apply(h: &Matrix3<f64>, p: &P2) -> P2 {
    let v = h * Vector3::new(p.x, p.y, 1.0);
    P2::new(v.x / v.z, v.y / v.z)
}

/// Hartley normalisation: centroid to the origin, mean distance √2.
fn normaliser(pts: &[P2]) -> Option<Matrix3<f64>> {
    let n = pts.len() as f64;
    let c = pts
        .iter()
        .fold(nalgebra::Vector2::zeros(), |a, p| a + p.coords)
        / n;
    let mean = pts.iter().map(|p| (p.coords - c).norm()).sum::<f64>() / n;
    if mean <= 1e-12 || !mean.is_finite() {
        return None;
    }
    // Collinear points fix no homography: the scatter must be two-dimensional.
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in pts {
        let d = (p.coords - c) / mean;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
    }
    if (sxx * syy - sxy * sxy) / (n * n) < 1e-6 {
        return None;
    }
    let s = std::f64::consts::SQRT_2 / mean;
    Some(Matrix3::new(
        s,
        0.0,
        -s * c.x,
        0.0,
        s,
        -s * c.y,
        0.0,
        0.0,
        1.0,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dlt_recovers_the_simulated_camera() {
        let cam = Camera::default();
        let exact = Calibration::from_camera(&cam);
        let pairs: Vec<PointPair> = [
            (-0.3, -0.2),
            (0.3, -0.2),
            (0.3, 0.2),
            (-0.3, 0.2),
            (0.05, 0.1),
        ]
        .iter()
        .map(|&(x, y)| {
            let p = exact.to_pixel(P2::new(x, y));
            PointPair {
                pixel: [p.x, p.y],
                table: [x, y],
            }
        })
        .collect();
        for k in [4, 5] {
            let cal = Calibration::from_pairs(&pairs[..k]).unwrap();
            assert!(cal.residual_px < 1e-9, "{}", cal.residual_px);
            let q = cal.to_table(P2::new(100.0, 400.0));
            let e = exact.to_table(P2::new(100.0, 400.0));
            assert!((q - e).norm() < 1e-9);
        }
    }

    #[test]
    fn too_few_or_collinear_pairs_are_errors() {
        let p = |u: f64, x: f64| PointPair {
            pixel: [u, u],
            table: [x, x],
        };
        assert_eq!(
            Calibration::from_pairs(&[p(0.0, 0.0), p(1.0, 1.0)]),
            Err(CalibrationError::TooFewPairs(2))
        );
        assert!(
            Calibration::from_pairs(&[p(0.0, 0.0), p(1.0, 1.0), p(2.0, 2.0), p(3.0, 3.0)]).is_err()
        );
    }

    #[test]
    fn residual_reports_noise() {
        let cam = Camera::default();
        let exact = Calibration::from_camera(&cam);
        let pts = [
            (-0.3, -0.2),
            (0.3, -0.2),
            (0.3, 0.2),
            (-0.3, 0.2),
            (0.0, 0.0),
            (0.1, -0.1),
        ];
        let pairs: Vec<PointPair> = pts
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| {
                let p = exact.to_pixel(P2::new(x, y));
                let e = if i % 2 == 0 { 1.0 } else { -1.0 };
                PointPair {
                    pixel: [p.x + e, p.y],
                    table: [x, y],
                }
            })
            .collect();
        let cal = Calibration::from_pairs(&pairs).unwrap();
        assert!(
            cal.residual_px > 0.1 && cal.residual_px < 1.0,
            "{}",
            cal.residual_px
        );
    }
}
