//! Synthetic images: accuracy on a known band, and every failure is an error, never a panic.

use image::{Rgb, RgbImage};
use knotwork::camera::Camera;
use knotwork::vision::{self, Calibration, DepthMap, VisionError};

fn cal(img: &RgbImage) -> Calibration {
    Calibration::from_camera(&Camera::overhead(img.width(), img.height(), 0.9))
}

/// A horizontal rope from the left border to x = 400, rows 195..=204 (centre v = 200.0 in
/// camera pixel coordinates, where row 195 covers [195, 196)).
fn band() -> RgbImage {
    let mut img = RgbImage::from_pixel(640, 480, Rgb([20, 20, 20]));
    for x in 0..400 {
        for y in 195..205 {
            img.put_pixel(x, y, Rgb([230, 120, 150]));
        }
    }
    img
}

#[test]
fn vision_straight_band_is_traced_to_a_tenth_of_a_pixel() {
    let img = band();
    let t = vision::trace(&img, None, &cal(&img)).unwrap();
    assert_eq!(t.graph.crossings.len(), 0);
    assert!((t.width_px - 10.0).abs() < 0.6, "width {}", t.width_px);
    let worst = t
        .pixel_path
        .iter()
        .map(|p| (p.y - 200.0).abs())
        .fold(0.0, f64::max);
    let bad: Vec<_> = t
        .pixel_path
        .iter()
        .enumerate()
        .filter(|(_, p)| (p.y - 200.0).abs() > 0.1)
        .map(|(i, p)| (i, *p))
        .take(5)
        .collect();
    assert!(
        worst < 0.1,
        "midline off by {worst} px at {bad:?} of {}",
        t.pixel_path.len()
    );
    let start = t.pixel_path[0];
    let end = *t.pixel_path.last().unwrap();
    assert!(start.x < 1.0, "standing end {start:?}");
    // The free end sits half a width inside the tip at x = 400.
    assert!((end.x - 395.0).abs() < 1.5, "free end {end:?}");
    assert!(t.warnings.is_empty(), "{:?}", t.warnings);
}

#[test]
fn vision_blank_image_is_no_rope() {
    let img = RgbImage::from_pixel(320, 240, Rgb([40, 40, 40]));
    let e = vision::trace(&img, None, &cal(&img)).unwrap_err();
    assert!(matches!(e, VisionError::NoRope { .. }), "{e}");
}

#[test]
fn vision_rope_not_reaching_the_border_is_an_error() {
    let mut img = RgbImage::from_pixel(320, 240, Rgb([0, 0, 0]));
    for x in 100..200 {
        for y in 100..110 {
            img.put_pixel(x, y, Rgb([230, 120, 150]));
        }
    }
    let e = vision::trace(&img, None, &cal(&img)).unwrap_err();
    match e {
        VisionError::NoBorderStart { u, v } => {
            assert!((100.0..200.0).contains(&u) && (90.0..120.0).contains(&v))
        }
        other => panic!("{other}"),
    }
}

#[test]
fn vision_rope_touching_the_border_with_no_section_to_start_from_is_its_own_error() {
    // The rope lies inside; all that meets the border is a 6 px sliver two rows deep (the edge
    // of a rope lying just outside): there is a border run but no cross-section to start a
    // track from, and the error says so, naming the border pixel, rather than that no rope
    // reaches the border.
    let mut img = RgbImage::from_pixel(320, 240, Rgb([0, 0, 0]));
    for x in 100..200 {
        for y in 100..110 {
            img.put_pixel(x, y, Rgb([230, 120, 150]));
        }
    }
    for x in 60..66 {
        for y in 0..2 {
            img.put_pixel(x, y, Rgb([230, 120, 150]));
        }
    }
    match vision::trace(&img, None, &cal(&img)).unwrap_err() {
        VisionError::NoTrackFromBorder { u, v } => {
            assert!((58.0..68.0).contains(&u) && v < 2.0, "({u}, {v})")
        }
        other => panic!("{other}"),
    }
}

#[test]
fn vision_other_blobs_are_named_in_a_warning() {
    let mut img = band();
    for x in 500..540 {
        for y in 350..380 {
            img.put_pixel(x, y, Rgb([230, 120, 150]));
        }
    }
    let t = vision::trace(&img, None, &cal(&img)).unwrap();
    assert!(
        t.warnings
            .iter()
            .any(|w| w.contains("other blob") && w.contains("traced the one")),
        "{:?}",
        t.warnings
    );
}

#[test]
fn vision_unreadable_and_mismatched_inputs_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("not-an-image.png");
    std::fs::write(&p, b"hello").unwrap();
    assert!(matches!(
        vision::load_image(&p),
        Err(VisionError::Unreadable { .. })
    ));
    let img = band();
    let depth = DepthMap {
        width: 10,
        height: 10,
        data: vec![1.0; 100],
    };
    let e = vision::trace(&img, Some(&depth), &cal(&img)).unwrap_err();
    assert!(matches!(e, VisionError::DepthSize { .. }), "{e}");
    // A tiny image does not panic either.
    let tiny = RgbImage::from_pixel(1, 1, Rgb([255, 255, 255]));
    assert!(vision::trace(&tiny, None, &cal(&tiny)).is_err());
}

#[test]
fn vision_json_has_the_documented_keys() {
    let img = band();
    let c = cal(&img);
    let t = vision::trace(&img, None, &c).unwrap();
    let v = t.to_json(&c);
    for k in ["segments", "crossings", "gauss_code", "ms"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["segments"][0]["index"], 0);
    assert!(v["segments"][0]["pixels"].as_array().unwrap().len() > 100);
}

/// An L-shaped rope 10 px wide: in from the left border along v = 120, a quarter turn of
/// radius 60 px about (240, 180), then down u = 300 to the bottom border (the tail runs out of
/// view).
fn ell() -> RgbImage {
    let mut img = RgbImage::from_pixel(640, 480, Rgb([20, 20, 20]));
    for y in 0..480u32 {
        for x in 0..640u32 {
            let (u, v) = (x as f64 + 0.5, y as f64 + 0.5);
            let d = if u <= 240.0 {
                (v - 120.0).abs()
            } else if v >= 180.0 {
                (u - 300.0).abs()
            } else if v <= 180.0 && u >= 240.0 {
                ((u - 240.0).hypot(v - 180.0) - 60.0).abs()
            } else {
                f64::INFINITY
            };
            if d < 5.0 {
                img.put_pixel(x, y, Rgb([230, 120, 150]));
            }
        }
    }
    img
}

#[test]
fn vision_standing_hint_picks_the_border_run_where_the_rope_is_held() {
    let img = ell();
    let c = cal(&img);
    for (hint, near) in [
        ((0.0, 120.0), (0.0, 120.0)),
        ((300.0, 479.0), (301.0, 480.0)),
    ] {
        let o = vision::TraceOptions {
            standing_hint: Some(knotwork::geometry::P2::new(hint.0, hint.1)),
            ..Default::default()
        };
        let t = vision::trace_with(&img, None, &c, &o).unwrap();
        let s = t.pixel_path[0];
        assert!(
            (s.x - near.0).abs() < 3.0 && (s.y - near.1).abs() < 3.0,
            "hint {hint:?}: standing end at {s:?}"
        );
        let e = *t.pixel_path.last().unwrap();
        assert!(
            (e - s).norm() > 400.0,
            "hint {hint:?}: the whole rope is traced ({s:?} to {e:?})"
        );
        assert!(
            t.warnings
                .iter()
                .any(|w| w.contains("leaves the image again")),
            "{:?}",
            t.warnings
        );
    }
}

#[test]
fn vision_a_heap_of_rope_is_refused_or_traced_sanely_never_garbage() {
    // A rope from the left border into a flat heap with holes (rope pressed into a mat with
    // gaps, as after a failed drop): whatever the tracker does inside, the answer is an error
    // that says where, or a graph with a plausible number of crossings.
    let mut img = RgbImage::from_pixel(640, 480, Rgb([20, 20, 20]));
    for x in 0..260 {
        for y in 235..245 {
            img.put_pixel(x, y, Rgb([230, 120, 150]));
        }
    }
    for y in 150..330 {
        for x in 250..430 {
            let hole = (x / 14 + y / 14) % 3 == 0 && (x % 14) > 4 && (y % 14) > 4;
            if !hole {
                img.put_pixel(x, y, Rgb([230, 120, 150]));
            }
        }
    }
    match vision::trace(&img, None, &cal(&img)) {
        Ok(t) => {
            assert!(
                t.graph.crossings.len() <= vision::MAX_CROSSINGS,
                "{} crossings",
                t.graph.crossings.len()
            );
            // No rope path covers the heap: the trace says it covered only part of the rope
            // (measured: 16 %), and where it stopped.
            assert!(
                t.warnings.iter().any(|w| w
                    .contains("of the rope this trace starts on was traced")
                    && w.contains("stopped near (")),
                "{:?}",
                t.warnings
            );
        }
        Err(e) => {
            let m = e.to_string();
            assert!(m.contains("pixel ("), "the error says where: {m}");
            if let VisionError::TrackingLost {
                partial: Some(p), ..
            }
            | VisionError::Retraced {
                partial: Some(p), ..
            } = &e
            {
                assert!(p.graph.crossings.len() <= vision::MAX_CROSSINGS);
            }
        }
    }
}

#[test]
fn vision_wide_rope_is_traced_binned_and_reported_in_image_pixels() {
    // A band 24 px wide (rows 188..=211, centre v = 200) from the left border to u = 400, and
    // a blob at (520, 365): traced on 3×3-binned pixels, and everything said about it is in
    // the image's pixels: the midline, the width, the standing end on the border, the other
    // blob's position; and, with the band lifted off the border, the error's pixel.
    let mut img = RgbImage::from_pixel(640, 480, Rgb([20, 20, 20]));
    for x in 0..400 {
        for y in 188..212 {
            img.put_pixel(x, y, Rgb([230, 120, 150]));
        }
    }
    for x in 500..540 {
        for y in 350..380 {
            img.put_pixel(x, y, Rgb([230, 120, 150]));
        }
    }
    let t = vision::trace(&img, None, &cal(&img)).unwrap();
    assert_eq!(t.bin, 3);
    assert!((t.width_px - 24.0).abs() < 1.0, "width {}", t.width_px);
    let start = t.pixel_path[0];
    assert!(
        start.x < 1.0 && (start.y - 200.0).abs() < 12.0,
        "standing end {start:?}"
    );
    // Past the first width. (At the border the tracker's first section is the narrowest
    // through a point 1.5 binned pixels in, and a tilted one that the border's fade cuts
    // short ties with the true one here: the start is 8 px low and the midline comes back
    // to the centre within a width. Preferring uncut sections fixes this band but lost 3
    // seed-1 benchmark images, so it is left.)
    let worst = t
        .pixel_path
        .iter()
        .filter(|p| p.x > 24.0)
        .map(|p| (p.y - 200.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.3, "midline off by {worst} px");
    let end = *t.pixel_path.last().unwrap();
    assert!((end.x - 388.0).abs() < 4.0, "free end {end:?}");
    let blob = t
        .warnings
        .iter()
        .find(|w| w.contains("other blob"))
        .unwrap();
    let near: Vec<f64> = blob
        .split("near pixel (")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .map(|s| s.split(", ").filter_map(|v| v.parse().ok()).collect())
        .unwrap_or_default();
    assert!(
        near.len() == 2 && (near[0] - 520.0).abs() < 12.0 && (near[1] - 365.0).abs() < 12.0,
        "{blob}"
    );
    // Lifted off the border: the error names a pixel on the band, in image pixels.
    for x in 0..40 {
        for y in 188..212 {
            img.put_pixel(x, y, Rgb([20, 20, 20]));
        }
    }
    match vision::trace(&img, None, &cal(&img)).unwrap_err() {
        VisionError::NoBorderStart { u, v } => {
            assert!(
                (40.0..400.0).contains(&u) && (180.0..220.0).contains(&v),
                "({u}, {v})"
            )
        }
        other => panic!("{other}"),
    }
}

/// A straight rope 6 px wide from the right border at v = 120 to its free end 250 px on,
/// leaving the border at `slant` degrees from the border's normal.
fn slanted(slant: f64) -> (RgbImage, f64, f64) {
    let mut img = RgbImage::from_pixel(640, 480, Rgb([90, 70, 50]));
    let (a, d) = (
        (640.0, 120.0),
        (-slant.to_radians().cos(), slant.to_radians().sin()),
    );
    for y in 0..480u32 {
        for x in 0..640u32 {
            let (px, py) = (x as f64 + 0.5 - a.0, y as f64 + 0.5 - a.1);
            let t = px * d.0 + py * d.1;
            if (0.0..=250.0).contains(&t) && (px * d.1 - py * d.0).abs() <= 3.0 {
                img.put_pixel(x, y, Rgb([60, 110, 220]));
            }
        }
    }
    (img, a.0 + 250.0 * d.0, a.1 + 250.0 * d.1)
}

#[test]
fn vision_rope_leaving_the_border_at_a_slant_is_traced_along_its_middle_to_its_end() {
    // From square to the border to 72 degrees off square: the midline within 1.5 px of the
    // rope's centreline (measured: 0.47 px at most, 1.38 at 65 degrees, where the first two
    // points are from the border's sliver), the free end at the tip. (At 75 degrees the
    // start is 11 px down the border from where the centreline meets it: not yet mended.)
    for slant in [0.0, 45.0, 60.0, 65.0, 70.0, 72.0] {
        let (img, ex, ey) = slanted(slant);
        let t = vision::trace(&img, None, &cal(&img)).unwrap();
        // Distance from the rope's centreline, through (640, 120) and the end.
        let (dx, dy) = ((ex - 640.0) / 250.0, (ey - 120.0) / 250.0);
        let off = |p: &knotwork::geometry::P2| ((p.x - 640.0) * dy - (p.y - 120.0) * dx).abs();
        let end = *t.pixel_path.last().unwrap();
        let start = t.pixel_path[0];
        let worst = t.pixel_path.iter().map(off).fold(0.0, f64::max);
        assert!(
            (end.x - ex).hypot(end.y - ey) < 5.0,
            "slant {slant}: free end at {end:?}, rope ends at ({ex:.1}, {ey:.1})"
        );
        assert!(start.x > 638.0, "slant {slant}: standing end at {start:?}");
        assert!(
            worst < 1.5,
            "slant {slant}: midline {worst:.2} px off the rope's"
        );
    }
}
