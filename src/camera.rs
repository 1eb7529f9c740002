//! The overhead pinhole camera, one value shared by the renderer (`sim::camera`) and by
//! vision: intrinsics plus a pose looking straight down at the table.
//!
//! Pixel (u, v) has u to the right and v down; the table frame has x to the image's right and
//! y to the image's top, so v grows as y falls. The mapping of the table plane (z = 0) to pixels
//! is a homography, which is what vision's calibration estimates for a real camera.

use crate::geometry::{P2, P3};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// A pinhole camera looking straight down (−z) from `position` in the table frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Focal lengths in pixels.
    pub fx: f64,
    pub fy: f64,
    /// Principal point in pixels.
    pub cx: f64,
    pub cy: f64,
    /// Centre of projection in the table frame (m); z is the height above the table.
    pub position: [f64; 3],
}

impl Default for Camera {
    fn default() -> Self {
        Camera::overhead(640, 480, 0.9)
    }
}

impl Camera {
    /// A camera 1.5 m above the table's centre whose image spans `view_width` metres of the
    /// table across its width.
    pub fn overhead(width: u32, height: u32, view_width: f64) -> Camera {
        let h = 1.5;
        let f = width as f64 * h / view_width;
        Camera {
            width,
            height,
            fx: f,
            fy: f,
            cx: width as f64 / 2.0,
            cy: height as f64 / 2.0,
            position: [0.0, 0.0, h],
        }
    }

    /// Depth along the optical axis of a table point (m): distance below the camera.
    pub fn depth_of(&self, p: &P3) -> f64 {
        self.position[2] - p.z
    }

    /// Projects a table-frame point to pixels; `None` at or above the camera.
    pub fn project(&self, p: &P3) -> Option<P2> {
        let d = self.depth_of(p);
        if d <= 1e-9 {
            return None;
        }
        let u = self.cx + self.fx * (p.x - self.position[0]) / d;
        let v = self.cy - self.fy * (p.y - self.position[1]) / d;
        Some(P2::new(u, v))
    }

    /// The table-plane point (at height `z`) seen at pixel `px`.
    pub fn unproject(&self, px: &P2, z: f64) -> P3 {
        let d = self.position[2] - z;
        P3::new(
            self.position[0] + (px.x - self.cx) * d / self.fx,
            self.position[1] - (px.y - self.cy) * d / self.fy,
            z,
        )
    }

    /// The exact homography taking table-plane points (x, y, 1) at z = 0 to pixels (u, v, 1).
    pub fn table_to_pixel_homography(&self) -> Matrix3<f64> {
        let h = self.position[2];
        let [tx, ty, _] = self.position;
        Matrix3::new(
            self.fx / h,
            0.0,
            self.cx - self.fx * tx / h,
            0.0,
            -self.fy / h,
            self.cy + self.fy * ty / h,
            0.0,
            0.0,
            1.0,
        )
    }

    /// Metres of table per pixel at the table plane (mean of both axes).
    pub fn metres_per_pixel(&self) -> f64 {
        self.position[2] * 0.5 * (1.0 / self.fx + 1.0 / self.fy)
    }

    /// Whether a pixel lies inside the image.
    pub fn contains(&self, px: &P2) -> bool {
        px.x >= 0.0 && px.y >= 0.0 && px.x < self.width as f64 && px.y < self.height as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_centre_is_image_centre_and_axes_match_the_convention() {
        let c = Camera::default();
        let centre = c.project(&P3::origin()).unwrap();
        assert_eq!((centre.x, centre.y), (320.0, 240.0));
        let right = c.project(&P3::new(0.1, 0.0, 0.0)).unwrap();
        let up = c.project(&P3::new(0.0, 0.1, 0.0)).unwrap();
        assert!(right.x > 320.0 && up.y < 240.0);
        // 0.9 m across 640 px.
        assert!((right.x - 320.0 - 0.1 * 640.0 / 0.9).abs() < 1e-9);
    }

    #[test]
    fn project_unproject_and_homography_agree() {
        let c = Camera::overhead(1280, 960, 1.0);
        let p = P3::new(0.123, -0.2, 0.0);
        let px = c.project(&p).unwrap();
        let back = c.unproject(&px, 0.0);
        assert!((back - p).norm() < 1e-12);
        let h = c.table_to_pixel_homography() * nalgebra::Vector3::new(p.x, p.y, 1.0);
        assert!((h.x / h.z - px.x).abs() < 1e-9 && (h.y / h.z - px.y).abs() < 1e-9);
    }
}
