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
