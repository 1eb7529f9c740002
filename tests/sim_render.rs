//! The overhead renderer: geometry of the depth image, the darker band on an under-strand,
//! determinism, sensor noise and texture, the render truth.

use knotwork::camera::Camera;
use knotwork::geometry::P3;
use knotwork::sim::{RenderOptions, Renderer, RopeSpec, StartOptions, World, render};

/// A strand along x crossed by a strand along y lying on top of it (1 cm rope).
fn crossing() -> Vec<P3> {
    let d = 0.01;
    let mut pts: Vec<P3> = (0..=40)
        .map(|i| P3::new(-0.2 + 0.01 * i as f64, 0.0, d / 2.0))
        .collect();
    // Turn and come back across at x = 0.1, over the first strand.
    pts.push(P3::new(0.22, 0.05, d / 2.0));
    pts.extend((0..=30).map(|i| {
        let y = 0.1 - 0.01 * i as f64;
        let z = d / 2.0 + d * (-(y * y) / (2.0 * 0.02f64.powi(2))).exp();
        P3::new(0.1, y, z)
    }));
    pts
}

#[test]
fn depth_is_the_distance_below_the_camera_and_the_over_strand_is_nearer() {
    let cam = Camera::default();
    let r = Renderer::new(cam.clone(), RenderOptions::clean());
    let f = r.render_rope(&crossing(), 0.01, [230, 230, 220]);
    let at = |x: f64, y: f64, z: f64| {
        let p = cam.project(&P3::new(x, y, z)).unwrap();
        f.depth_at(p.x as u32, p.y as u32).unwrap()
    };
    // Bare table: the camera's height.
    assert!((at(0.3, 0.25, 0.0) - 1.5).abs() < 1e-6);
    // Top of the lone strand (1 cm high), of the over-strand at the crossing (2 cm high).
    assert!(
        (at(-0.1, 0.0, 0.01) - 1.49).abs() < 0.0015,
        "{}",
        at(-0.1, 0.0, 0.01)
    );
    assert!(
        (at(0.1, 0.0, 0.02) - 1.48).abs() < 0.0015,
        "{}",
        at(0.1, 0.0, 0.02)
    );
    let mm = f.depth_mm();
    let p = cam.project(&P3::new(0.3, 0.25, 0.0)).unwrap();
    assert_eq!(mm.get_pixel(p.x as u32, p.y as u32).0[0], 1500);
}

#[test]
fn the_under_strand_is_darker_beside_the_over_strand() {
    let cam = Camera::default();
    let r = Renderer::new(cam.clone(), RenderOptions::clean());
    let f = r.render_rope(&crossing(), 0.01, [230, 230, 220]);
    let lum = |x: f64| {
        let p = cam.project(&P3::new(x, 0.0, 0.01)).unwrap();
        let c = f.rgb.get_pixel(p.x as u32, p.y as u32).0;
        c.iter().map(|&v| v as f64).sum::<f64>() / 3.0
    };
    let far = lum(-0.1);
    // Just beside the over-strand (1 cm wide, at x = 0.1).
    let near = lum(0.1 - 0.009).min(lum(0.1 + 0.009));
    let table = {
        let p = cam.project(&P3::new(-0.1, 0.1, 0.0)).unwrap();
        let c = f.rgb.get_pixel(p.x as u32, p.y as u32).0;
        c.iter().map(|&v| v as f64).sum::<f64>() / 3.0
    };
    assert!(far > table + 60.0, "rope {far} table {table}");
    assert!(
        near < far - 12.0,
        "beside the crossing {near}, elsewhere {far}"
    );
}

#[test]
fn the_same_seed_renders_the_same_image_and_truth_matches_the_world() {
    let spec = RopeSpec::preset("nylon-12mm").unwrap();
    let w1 = World::random_start(spec.clone(), 3, &StartOptions::default()).unwrap();
    let w2 = World::random_start(spec, 3, &StartOptions::default()).unwrap();
    assert_eq!(w1.centerline(), w2.centerline());
    let r = Renderer::new(Camera::default(), RenderOptions::harsh());
    let a = r.render(&w1);
    let b = r.render(&w2);
    assert_eq!(a.rgb.as_raw(), b.rgb.as_raw());
    // A second renderer with the same options draws the same frame (the cached table texture
    // and noise pattern depend only on the options); the speed is in benches/vision.rs.
    let r2 = Renderer::new(Camera::default(), RenderOptions::harsh());
    assert_eq!(r2.render(&w1).rgb.as_raw(), a.rgb.as_raw());
    let truth = render::truth_json(&w1, &Camera::default(), 3).unwrap();
    assert_eq!(truth["crossings"], 0);
    assert_eq!(
        truth["centerline"].as_array().unwrap().len(),
        w1.rope.x.len()
    );
    // The rope enters the image at its border (the standing end is off the table edge).
    let e = truth["border_entry_pixel"].as_array().unwrap();
    let (u, v) = (e[0].as_f64().unwrap(), e[1].as_f64().unwrap());
    // Within one segment (1.2 cm, 9 px) of the border.
    assert!(
        u < 10.0 || v < 10.0 || u > 630.0 || v > 470.0,
        "entry at ({u}, {v})"
    );
}

#[test]
fn sensor_noise_has_the_asked_spread_and_the_table_its_texture() {
    let cam = Camera::default();
    let spread = |o: RenderOptions| {
        let f = Renderer::new(cam.clone(), o).render_rope(&crossing(), 0.01, [230, 230, 220]);
        // A patch of bare table well away from the rope (rows 400.., columns 20..220).
        let mut v = Vec::new();
        for y in 400..470 {
            for x in 20..220 {
                v.push(f.rgb.get_pixel(x, y).0[1] as f64);
            }
        }
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let flat = RenderOptions {
        noise_sigma: 0.0,
        table_texture: false,
        blur: false,
        ..RenderOptions::clean()
    };
    assert!(spread(flat.clone()) < 0.6, "{}", spread(flat.clone()));
    let noisy = spread(RenderOptions {
        noise_sigma: 6.0,
        ..flat.clone()
    });
    assert!((noisy - 6.0).abs() < 0.6, "noise sd {noisy}");
    let grain = spread(RenderOptions {
        table_texture: true,
        ..flat
    });
    assert!(grain > 2.0, "texture sd {grain}");
}
