//! Plane and space geometry shared by every part: polylines with arc length, angles, and
//! segment intersection in the table plane (top-down projection).
//!
//! Table frame: origin at the table's centre, z up toward the camera, x to the image's right,
//! y to the image's top; metres and radians.

mod polyline;

pub use polyline::{Polyline, PolylinePoint};

use nalgebra::{Point2, Point3, Vector2};

/// A point in the table frame (metres).
pub type P3 = Point3<f64>;
/// A point in the table plane (metres) or an image (pixels).
pub type P2 = Point2<f64>;
/// A direction or displacement in the plane.
pub type V2 = Vector2<f64>;

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a % two_pi;
    if r <= -std::f64::consts::PI {
        r += two_pi;
    } else if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

/// The z component of the 2-D cross product `a × b`; positive when `b` is counterclockwise of `a`.
pub fn cross2(a: &V2, b: &V2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The heading of a plane vector, counterclockwise from +x, in (−π, π].
pub fn heading(v: &V2) -> f64 {
    v.y.atan2(v.x)
}

/// A unit vector at heading `a`.
pub fn unit(a: f64) -> V2 {
    V2::new(a.cos(), a.sin())
}

/// Where two closed plane segments `p0p1` and `q0q1` properly intersect, as parameters
/// `(s, t)` in [0, 1] along each. Collinear overlaps and parallel pieces return `None`: a
/// crossing of a rope is a transversal meeting, and touching end-to-end is handled by callers
/// that own the segment topology.
pub fn segment_intersection(p0: &P2, p1: &P2, q0: &P2, q1: &P2) -> Option<(f64, f64)> {
    let r = p1 - p0;
    let s = q1 - q0;
    let denom = cross2(&r, &s);
    let scale = r.norm() * s.norm();
    if scale == 0.0 || denom.abs() <= 1e-12 * scale {
        return None;
    }
    let qp = q0 - p0;
    let t = cross2(&qp, &s) / denom;
    let u = cross2(&qp, &r) / denom;
    if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
        Some((t, u))
    } else {
        None
    }
}

/// Projects a table point to the plane (drops z).
pub fn top(p: &P3) -> P2 {
    P2::new(p.x, p.y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn crossing_segments_meet_in_the_middle() {
        let hit = segment_intersection(
            &P2::new(-1.0, 0.0),
            &P2::new(1.0, 0.0),
            &P2::new(0.0, -1.0),
            &P2::new(0.0, 1.0),
        );
        let (s, t) = hit.expect("they cross");
        assert!((s - 0.5).abs() < 1e-12 && (t - 0.5).abs() < 1e-12);
    }

    #[test]
    fn parallel_and_collinear_segments_do_not_cross() {
        let a = P2::new(0.0, 0.0);
        let b = P2::new(1.0, 0.0);
        assert!(segment_intersection(&a, &b, &P2::new(0.0, 1e-9), &P2::new(1.0, 1e-9)).is_none());
        assert!(segment_intersection(&a, &b, &P2::new(0.5, 0.0), &P2::new(2.0, 0.0)).is_none());
    }

    proptest! {
        #[test]
        fn wrapped_angles_stay_in_range_and_keep_direction(a in -100.0f64..100.0) {
            let w = wrap_angle(a);
            prop_assert!(w > -std::f64::consts::PI - 1e-12 && w <= std::f64::consts::PI + 1e-12);
            prop_assert!((w.cos() - a.cos()).abs() < 1e-9 && (w.sin() - a.sin()).abs() < 1e-9);
        }
    }
}
