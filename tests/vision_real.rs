//! Real photographs (mBEST S1 set): each must be traced end to end, border to free end, and
//! the traced centreline drawn at width (mask area ÷ length) must match the threshold mask with
//! DICE ≥ 0.94 per photo and ≥ 0.96 on average.

use knotwork::camera::Camera;
use knotwork::vision::{self, Calibration, metrics::coverage_dice};
use std::path::PathBuf;

const PHOTOS: [u32; 8] = [0, 7, 12, 17, 25, 38, 52, 65];

/// Each photo's crossing count, read off the masks by eye: the loops and overlaps of each.
const CROSSINGS: [(u32, usize); 8] = [
    (0, 1),
    (7, 2),
    (12, 2),
    (17, 1),
    (25, 3),
    (38, 1),
    (52, 2),
    (65, 1),
];

fn folder() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/real-rope");
    if dir.join("img0.jpg").exists() {
        Some(dir)
    } else if std::env::var_os("CI").is_some() {
        panic!(
            "CI is set but the real photos are missing at {}",
            dir.display()
        );
    } else {
        eprintln!("notice: {} absent; real-photo tests skipped", dir.display());
        None
    }
}

#[test]
fn vision_real_photos_are_traced_end_to_end_with_high_coverage() {
    let Some(dir) = folder() else { return };
    let mut total = 0.0;
    let mut report = Vec::new();
    for n in PHOTOS {
        let img = vision::load_image(&dir.join(format!("img{n}.jpg"))).unwrap();
        let mask = image::open(dir.join(format!("img{n}_mask.png")))
            .unwrap()
            .to_luma8();
        let cal = Calibration::from_camera(&Camera::overhead(img.width(), img.height(), 0.9));
        let t = vision::trace(&img, None, &cal).unwrap_or_else(|e| panic!("img{n}: {e}"));
        let start = t.pixel_path[0];
        let (w, h) = (img.width() as f64 - 1.0, img.height() as f64 - 1.0);
        let on_border = start.x < 1.0 || start.y < 1.0 || start.x > w - 1.0 || start.y > h - 1.0;
        assert!(
            on_border,
            "img{n}: standing end {start:?} is not on the border"
        );
        let (dice, width) = coverage_dice(&mask, &t.pixel_path);
        report.push(format!(
            "img{n}: dice {dice:.4} width {width:.1} px crossings {} {}",
            t.graph.crossings.len(),
            t.graph.gauss_code()
        ));
        assert!(
            dice >= 0.97,
            "img{n}: DICE {dice:.4} < 0.97\n{}",
            report.join("\n")
        );
        total += dice;
    }
    let mean = total / PHOTOS.len() as f64;
    eprintln!("{}\nmean dice {mean:.4}", report.join("\n"));
    assert!(mean >= 0.975, "mean DICE {mean:.4} < 0.975");
}

#[test]
fn vision_real_photos_have_the_crossings_where_they_are() {
    let Some(dir) = folder() else { return };
    for (n, k) in CROSSINGS {
        let img = vision::load_image(&dir.join(format!("img{n}.jpg"))).unwrap();
        let cal = Calibration::from_camera(&Camera::overhead(img.width(), img.height(), 0.9));
        let t = vision::trace(&img, None, &cal).unwrap();
        assert_eq!(
            t.graph.crossings.len(),
            k,
            "img{n}: {}",
            t.graph.gauss_code()
        );
        assert_eq!(t.graph.segment_count(), 2 * k + 1);
    }
}

/// The photos seen through other cameras: mirrored, turned a quarter, 25 % smaller and 30 %
/// darker. Nothing in the tracker may depend on which way the rope leaves the image, how wide it
/// is in pixels or how bright the light is, so each variant must trace as its photo does: every
/// crossing found and DICE ≥ 0.94 against the mask transformed alike. (A stand-in for photos
/// not seen: the same eight, but none of them as tuned.)
#[test]
fn vision_real_photos_trace_alike_mirrored_turned_smaller_and_darker() {
    use image::{GrayImage, RgbImage, imageops};
    let Some(dir) = folder() else { return };
    type Variant = fn(&RgbImage, &GrayImage) -> (RgbImage, GrayImage);
    let variants: [(&str, Variant); 4] = [
        ("mirrored", |i, m| {
            (imageops::flip_horizontal(i), imageops::flip_horizontal(m))
        }),
        ("turned", |i, m| {
            (imageops::rotate90(i), imageops::rotate90(m))
        }),
        ("smaller", |i, m| {
            let (w, h) = (i.width() * 3 / 4, i.height() * 3 / 4);
            let small = imageops::resize(i, w, h, imageops::FilterType::Triangle);
            let mut mask = imageops::resize(m, w, h, imageops::FilterType::Triangle);
            mask.pixels_mut()
                .for_each(|p| p.0[0] = if p.0[0] >= 128 { 255 } else { 0 });
            (small, mask)
        }),
        ("darker", |i, m| {
            let mut dark = i.clone();
            dark.pixels_mut()
                .for_each(|p| p.0 = p.0.map(|c| (c as f32 * 0.7).round() as u8));
            (dark, m.clone())
        }),
    ];
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for (n, k) in CROSSINGS {
        let img = vision::load_image(&dir.join(format!("img{n}.jpg"))).unwrap();
        let mask = image::open(dir.join(format!("img{n}_mask.png")))
            .unwrap()
            .to_luma8();
        for (name, make) in &variants {
            let (img, mask) = make(&img, &mask);
            let cal = Calibration::from_camera(&Camera::overhead(img.width(), img.height(), 0.9));
            match vision::trace(&img, None, &cal) {
                Ok(t) => {
                    let (dice, _) = coverage_dice(&mask, &t.pixel_path);
                    let found = t.graph.crossings.len();
                    report.push(format!("img{n} {name}: dice {dice:.4} crossings {found}"));
                    if dice < 0.94 || found != k {
                        failures.push(format!(
                            "img{n} {name}: dice {dice:.4}, {found} crossings (expected {k})"
                        ));
                    }
                }
                Err(e) => failures.push(format!("img{n} {name}: {e}")),
            }
        }
    }
    eprintln!("{}", report.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
