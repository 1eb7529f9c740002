//! Knot identity: PD codes from the standard tables, invariance under Reidemeister moves,
//! 3-D rope centrelines, and inputs that must not panic.

mod ropes;

use knotwork::geometry::P3;
use knotwork::knot::KnotGraph;
use knotwork::knot::identity::{
    BRAIDS, Closure, Diagram, Laurent, Xing, alexander, identify, identify_both, identify_diagram,
    jones, table,
};
use proptest::prelude::*;
use std::f64::consts::TAU;

fn name_of_pd(code: &[[i64; 4]]) -> String {
    let d = Diagram::from_pd(code).expect("valid PD code");
    identify_diagram(&d, Closure::Over).name
}

fn name_of_rope(pts: &[P3], c: Closure) -> String {
    let g = KnotGraph::from_centerline(pts).expect("rope builds a graph");
    identify(&g, c).name
}

fn signs(pts: &[P3]) -> Vec<i8> {
    KnotGraph::from_centerline(pts)
        .unwrap()
        .crossings
        .iter()
        .map(|c| c.sign)
        .collect()
}

// PD codes as printed in the Knot Atlas / KnotInfo (X[a,b,c,d] from the incoming under edge,
// counterclockwise). Read in that convention, the 3_1 and 5_1 codes have positive crossings,
// which our table (Knot Atlas braid words, Jones polynomials as printed there) calls 3_1* and
// 5_1*; the mirrors are checked too.
const PD_3_1: &[[i64; 4]] = &[[1, 5, 2, 4], [3, 1, 4, 6], [5, 3, 6, 2]];
const PD_4_1: &[[i64; 4]] = &[[4, 2, 5, 1], [8, 6, 1, 5], [6, 3, 7, 4], [2, 7, 3, 8]];
const PD_5_1: &[[i64; 4]] = &[
    [2, 8, 3, 7],
    [4, 10, 5, 9],
    [6, 2, 7, 1],
    [8, 4, 9, 3],
    [10, 6, 1, 5],
];
const PD_5_2: &[[i64; 4]] = &[
    [1, 4, 2, 5],
    [3, 8, 4, 9],
    [5, 10, 6, 1],
    [9, 6, 10, 7],
    [7, 2, 8, 3],
];
const PD_6_1: &[[i64; 4]] = &[
    [1, 4, 2, 5],
    [7, 10, 8, 11],
    [3, 9, 4, 8],
    [9, 3, 10, 2],
    [5, 12, 6, 1],
    [11, 6, 12, 7],
];
const PD_6_2: &[[i64; 4]] = &[
    [1, 4, 2, 5],
    [5, 10, 6, 11],
    [3, 9, 4, 8],
    [9, 3, 10, 2],
    [7, 12, 8, 1],
    [11, 6, 12, 7],
];
const PD_6_3: &[[i64; 4]] = &[
    [4, 2, 5, 1],
    [8, 4, 9, 3],
    [12, 9, 1, 10],
    [10, 5, 11, 6],
    [6, 11, 7, 12],
    [2, 8, 3, 7],
];
const PD_7_1: &[[i64; 4]] = &[
    [1, 9, 2, 8],
    [3, 11, 4, 10],
    [5, 13, 6, 12],
    [7, 1, 8, 14],
    [9, 3, 10, 2],
    [11, 5, 12, 4],
    [13, 7, 14, 6],
];

fn mirror_pd(code: &[[i64; 4]]) -> Vec<[i64; 4]> {
    let d = Diagram::from_pd(code).unwrap().mirror();
    d.pd_code().iter().map(|x| x.map(|v| v as i64)).collect()
}

/// A PD code of the torus knot T(3,4) = 8_19 from the braid (σ1σ2)⁴ — a different diagram
/// from the table's σ1³σ2σ1³σ2.
fn pd_8_19() -> Vec<[i64; 4]> {
    let d = Diagram::from_braid(3, &[1, 2, 1, 2, 1, 2, 1, 2]).unwrap();
    d.pd_code().iter().map(|x| x.map(|v| v as i64)).collect()
}

/// The expected name of a chiral knot's PD code: the table's (Knot Atlas) chirality of the
/// torus knots T(2, n) has negative crossings, so a diagram with positive writhe is the mirror.
fn by_writhe(code: &[[i64; 4]], base: &str) -> String {
    if Diagram::from_pd(code).unwrap().writhe() > 0 {
        format!("{base}*")
    } else {
        base.to_string()
    }
}

#[test]
fn standard_pd_codes_are_named() {
    assert_eq!(name_of_pd(PD_3_1), "3_1*");
    assert_eq!(name_of_pd(&mirror_pd(PD_3_1)), "3_1");
    assert_eq!(name_of_pd(PD_4_1), "4_1");
    assert_eq!(name_of_pd(&mirror_pd(PD_4_1)), "4_1");
    for (code, base) in [(PD_5_1, "5_1"), (PD_7_1, "7_1")] {
        assert_eq!(name_of_pd(code), by_writhe(code, base));
        let m = mirror_pd(code);
        assert_eq!(name_of_pd(&m), by_writhe(&m, base));
        assert_ne!(name_of_pd(&m), name_of_pd(code));
    }
    for (code, base) in [(PD_5_2, "5_2"), (PD_6_1, "6_1"), (PD_6_2, "6_2")] {
        let n = name_of_pd(code);
        assert!(n == base || n == format!("{base}*"), "{n}");
        let m = name_of_pd(&mirror_pd(code));
        assert!(m == base || m == format!("{base}*"), "{m}");
        assert_ne!(n, m, "{base} is chiral");
    }
    assert_eq!(name_of_pd(PD_6_3), "6_3");
    assert_eq!(name_of_pd(&mirror_pd(PD_6_3)), "6_3");
    assert_eq!(name_of_pd(&pd_8_19()), "8_19");
    assert_eq!(name_of_pd(&mirror_pd(&pd_8_19())), "8_19*");
}

#[test]
fn identification_reports_published_invariants() {
    let d = Diagram::from_pd(PD_4_1).unwrap();
    let id = identify_diagram(&d, Closure::Over);
    assert_eq!(id.determinant, Some(5));
    assert_eq!(id.alexander, Some(vec![-1, 3, -1]));
    let j = id.jones.unwrap();
    assert_eq!((j.min_degree, j.coefficients), (-2, vec![1, -1, 1, -1, 1]));
    // Right-handed trefoil: V = t + t³ − t⁴, Δ = t − 1 + t⁻¹, writhe 3.
    let id = identify_diagram(&Diagram::from_pd(PD_3_1).unwrap(), Closure::Over);
    let j = id.jones.unwrap();
    assert_eq!((j.min_degree, j.coefficients), (1, vec![1, 0, 1, -1]));
    assert_eq!(id.alexander, Some(vec![1, -1, 1]));
    assert_eq!(id.writhe, 3);
    // 5_2 (Knot Atlas): V = −t⁻⁶ + t⁻⁵ − t⁻⁴ + 2t⁻³ − t⁻² + t⁻¹, Δ = 2t − 3 + 2t⁻¹.
    let k52 = table().iter().find(|k| k.name == "5_2").unwrap();
    assert_eq!(k52.jones, Laurent::new(-6, vec![-1, 1, -1, 2, -1, 1]));
    assert_eq!(k52.alexander, Laurent::new(-1, vec![2, -3, 2]));
    // 6_1: V = t⁻⁴ − t⁻³ + t⁻² − 2t⁻¹ + 2 − t + t², det 9.
    let k61 = table().iter().find(|k| k.name == "6_1").unwrap();
    assert_eq!(k61.jones, Laurent::new(-4, vec![1, -1, 1, -2, 2, -1, 1]));
    assert_eq!(k61.alexander.eval(-1).map(i128::abs), Some(9));
    // 8_19 = T(3,4): V = t³ + t⁵ − t⁸.
    let k819 = table().iter().find(|k| k.name == "8_19").unwrap();
    assert_eq!(k819.jones, Laurent::new(3, vec![1, 0, 1, 0, 0, -1]));
}

#[test]
fn the_table_has_every_prime_knot_to_eight_crossings_and_tells_them_apart() {
    let t = table();
    assert_eq!(t.len(), 35, "35 prime knots + the unknot = 36 entries");
    let amph: Vec<&str> = t.iter().filter(|k| k.amphichiral).map(|k| k.name).collect();
    assert_eq!(amph, ["4_1", "6_3", "8_3", "8_9", "8_12", "8_17", "8_18"]);
    // Every (Alexander, Jones) pair is distinct, mirrors included.
    let mut seen = Vec::new();
    for k in t {
        for j in [k.jones.clone(), k.jones.invert_variable()] {
            let key = (k.alexander.clone(), j);
            if !seen.contains(&key) {
                seen.push(key);
            }
        }
    }
    assert_eq!(seen.len(), 2 * 35 - 7);
    assert_eq!(BRAIDS.len(), 35);
}

#[test]
fn granny_and_reef_are_connected_sums() {
    // Connected sum of braids: σ1³ on strands 1-2 and σ2^±3 on strands 2-3.
    let granny = Diagram::from_braid(3, &[1, 1, 1, 2, 2, 2]).unwrap();
    let reef = Diagram::from_braid(3, &[1, 1, 1, -2, -2, -2]).unwrap();
    assert_eq!(identify_diagram(&granny, Closure::Over).name, "3_1*#3_1*");
    assert_eq!(
        identify_diagram(&granny.mirror(), Closure::Over).name,
        "3_1#3_1"
    );
    assert_eq!(identify_diagram(&reef, Closure::Over).name, "3_1#3_1*");
    let f8_and_trefoil = Diagram::from_braid(4, &[-1, -1, -1, 2, -3, 2, -3]).unwrap();
    assert_eq!(
        identify_diagram(&f8_and_trefoil, Closure::Over).name,
        "3_1#4_1"
    );
}

#[test]
fn twenty_crossings_take_well_under_a_second() {
    // 8_19 # 5_1 # 7_1 in a 20-crossing braid, and a twisted T(3,10) braid.
    let words: [(usize, Vec<i32>); 2] = [
        (
            5,
            [vec![1, 1, 1, 2, 1, 1, 1, 2], vec![3; 5], vec![4; 7]].concat(),
        ),
        (3, [1, 2].repeat(9).into_iter().chain([1, -2]).collect()),
    ];
    for (strands, w) in words {
        let d = Diagram::from_braid(strands, &w).unwrap();
        assert_eq!(d.len(), 20);
        let t0 = std::time::Instant::now();
        let j = jones(&d).unwrap();
        let a = alexander(&d).unwrap();
        assert!(t0.elapsed().as_secs_f64() < 1.0, "{:?}", t0.elapsed());
        assert_eq!(j.eval(1), Some(1), "V(1) = 1 for a knot");
        assert_eq!(a.eval(1), Some(1));
    }
}

// ---------------------------------------------------------------- Reidemeister moves

/// A braid move that keeps the knot: R2 insertion, R3 (braid relation), far commutation,
/// conjugation, R1 (stabilisation).
fn apply_move(strands: &mut usize, w: &mut Vec<i32>, kind: u8, at: usize, g: i32) {
    let n = *strands as i32;
    match kind % 6 {
        0 => {
            // R2: insert σ σ⁻¹.
            let i = (g.unsigned_abs() as i32 % (n - 1)) + 1;
            let s = if g < 0 { -1 } else { 1 };
            let p = at % (w.len() + 1);
            w.splice(p..p, [s * i, -s * i]);
        }
        1 | 2 => {
            // R3: σi σj σi → σj σi σj for |i−j| = 1 with the same signs, or the mixed form
            // σi σj σi⁻¹ → σj⁻¹ σi σj.
            let len = w.len();
            for k in 0..len.saturating_sub(2) {
                let p = (at + k) % (len - 2);
                let (a, b, c) = (w[p], w[p + 1], w[p + 2]);
                if (a.abs() - b.abs()).abs() != 1 {
                    continue;
                }
                if a == c && a.signum() == b.signum() {
                    w[p..p + 3].copy_from_slice(&[b, a, b]);
                    return;
                }
                if a == -c && a > 0 && b > 0 {
                    w[p..p + 3].copy_from_slice(&[-b, a, b]);
                    return;
                }
            }
        }
        3 => {
            // Far commutation (planar isotopy).
            let len = w.len();
            for k in 0..len.saturating_sub(1) {
                let p = (at + k) % (len - 1);
                if (w[p].abs() - w[p + 1].abs()).abs() >= 2 {
                    w.swap(p, p + 1);
                    return;
                }
            }
        }
        4 => {
            // Conjugation: rotate the word (an isotopy of the closure).
            if !w.is_empty() {
                let r = at % w.len();
                w.rotate_left(r);
            }
        }
        _ => {
            // R1: Markov stabilisation, a new strand and one crossing σn^±1.
            if *strands < 7 {
                w.push(if g < 0 { -n } else { n });
                *strands += 1;
            }
        }
    }
}

/// An R1 kink inserted directly into a PD diagram on edge `e`.
fn add_kink(d: &mut Diagram, pick: usize, first_over: bool, sign: i8) {
    if d.crossings.is_empty() {
        return;
    }
    let max = d
        .crossings
        .iter()
        .flat_map(|x| [x.ui, x.uo, x.oi, x.oo])
        .max()
        .unwrap_or(0);
    let (k, e2) = (max + 1, max + 2);
    let xi = pick % d.crossings.len();
    // The edge leaving crossing xi on its under strand gets the kink.
    let e = d.crossings[xi].uo;
    for x in &mut d.crossings {
        if x.ui == e {
            x.ui = e2;
        } else if x.oi == e {
            x.oi = e2;
        }
    }
    d.crossings.push(if first_over {
        Xing {
            oi: e,
            oo: k,
            ui: k,
            uo: e2,
            sign,
        }
    } else {
        Xing {
            ui: e,
            uo: k,
            oi: k,
            oo: e2,
            sign,
        }
    });
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn invariants_survive_reidemeister_moves(
        knot in 0usize..10,
        moves in proptest::collection::vec((0u8..6, 0usize..64, -6i32..6), 1..12),
        kinks in proptest::collection::vec((0usize..64, any::<bool>(), any::<bool>()), 0..3),
    ) {
        let picks = ["3_1", "4_1", "5_2", "6_1", "6_2", "6_3", "7_4", "8_5", "8_19", "8_20"];
        let &(name, strands0, word0) = BRAIDS.iter().find(|b| b.0 == picks[knot]).unwrap();
        let d0 = Diagram::from_braid(strands0, word0).unwrap();
        let (j0, a0) = (jones(&d0).unwrap(), alexander(&d0).unwrap());
        let (mut strands, mut w) = (strands0, word0.to_vec());
        for (kind, at, g) in moves {
            apply_move(&mut strands, &mut w, kind, at, if g == 0 { 1 } else { g });
        }
        let mut d = Diagram::from_braid(strands, &w).unwrap();
        for (pick, over, positive) in kinks {
            add_kink(&mut d, pick, over, if positive { 1 } else { -1 });
        }
        // The moved diagram is a valid PD code.
        let code: Vec<[i64; 4]> = d.pd_code().iter().map(|x| x.map(|v| v as i64)).collect();
        let d = Diagram::from_pd(&code).unwrap();
        prop_assert_eq!(jones(&d).unwrap(), j0);
        prop_assert_eq!(alexander(&d).unwrap(), a0);
        prop_assert_eq!(identify_diagram(&d, Closure::Over).name, name);
    }
}

// ---------------------------------------------------------------- 3-D ropes

#[test]
fn straight_rope_is_the_unknot() {
    let pts: Vec<P3> = (0..50)
        .map(|i| P3::new(-0.5 + i as f64 * 0.02, 0.01 * (i as f64 * 0.3).sin(), 0.0))
        .collect();
    let g = KnotGraph::from_centerline(&pts).unwrap();
    let id = identify(&g, Closure::Over);
    assert_eq!(id.name, "unknot");
    // The wiggles cross the closing chord; simplification removes those crossings.
    assert_eq!(id.crossings_reduced, 0);
    assert_eq!(id.determinant, Some(1));
}

#[test]
fn overhand_is_a_trefoil_of_the_hand_it_was_tied() {
    let rope = ropes::overhand(600, false);
    let s = signs(&rope);
    assert_eq!(s.len(), 3);
    assert!(s.iter().all(|&x| x == s[0]));
    // Right-handed (positive) crossings are the Knot Atlas 3_1's mirror, 3_1*.
    let expect = if s[0] > 0 { "3_1*" } else { "3_1" };
    assert_eq!(name_of_rope(&rope, Closure::Over), expect);
    assert_eq!(name_of_rope(&rope, Closure::Under), expect);
    let mirror = ropes::overhand(600, true);
    assert!(signs(&mirror).iter().all(|&x| x == -s[0]));
    let other = if s[0] > 0 { "3_1" } else { "3_1*" };
    assert_eq!(name_of_rope(&mirror, Closure::Over), other);
}

#[test]
fn figure_eight_stevedore_and_figure_nine() {
    assert_eq!(
        name_of_rope(&ropes::figure_eight_rope(800), Closure::Over),
        "4_1"
    );
    assert_eq!(name_of_rope(&ropes::stevedore(40), Closure::Over), "6_1");
    let nine = ropes::braid_rope(3, &[-1, -1, -1, -2, 1, -2], 40, 0.3);
    assert_eq!(name_of_rope(&nine, Closure::Over), "5_2");
    let both = identify_both(&KnotGraph::from_centerline(&ropes::stevedore(40)).unwrap());
    assert!(!both.differ());
}

#[test]
fn slip_knot_is_the_unknot() {
    let rope = ropes::slip_knot(900);
    let g = KnotGraph::from_centerline(&rope).unwrap();
    assert!(g.crossings.len() >= 5, "{}", g.gauss_code());
    for c in [Closure::Over, Closure::Under] {
        let id = identify(&g, c);
        assert_eq!(id.name, "unknot", "{id}");
    }
}

fn transform(pts: &[P3], scale: f64, angle: f64) -> Vec<P3> {
    let (s, c) = angle.sin_cos();
    pts.iter()
        .map(|p| {
            P3::new(
                scale * (c * p.x - s * p.y),
                scale * (s * p.x + c * p.y),
                scale * p.z,
            )
        })
        .collect()
}

type RopeBuilder = Box<dyn Fn(usize) -> Vec<P3>>;

#[test]
fn scaling_rotating_and_resampling_keep_the_name() {
    let cases: [(&str, RopeBuilder); 3] = [
        ("over", Box::new(|n| ropes::overhand(n, false))),
        ("f8", Box::new(ropes::figure_eight_rope)),
        ("stevedore", Box::new(|n| ropes::stevedore(n / 10))),
    ];
    for (label, build) in cases {
        let base = name_of_rope(&build(600), Closure::Over);
        for n in [300, 1000, 2500] {
            assert_eq!(
                name_of_rope(&build(n), Closure::Over),
                base,
                "{label} n={n}"
            );
        }
        for (scale, angle) in [(0.1, 0.3), (7.0, 2.0), (1.0, -1.2), (0.003, 3.1)] {
            let t = transform(&build(600), scale, angle);
            assert_eq!(
                name_of_rope(&t, Closure::Over),
                base,
                "{label} {scale} {angle}"
            );
        }
    }
}

// ---------------------------------------------------------------- bad input

#[test]
fn bad_ropes_are_errors_or_answers_never_panics() {
    assert!(KnotGraph::from_centerline(&[]).is_err());
    assert!(KnotGraph::from_centerline(&[P3::origin()]).is_err());
    assert!(KnotGraph::from_centerline(&[P3::origin(); 5]).is_err());
    assert!(KnotGraph::from_centerline(&[P3::origin(), P3::new(f64::NAN, 0.0, 0.0)]).is_err());
    // Repeated points inside an otherwise fine rope.
    let mut rope = ropes::overhand(400, false);
    let dup: Vec<P3> = rope.iter().flat_map(|&p| [p, p]).collect();
    let expect = name_of_rope(&rope, Closure::Over);
    assert_eq!(name_of_rope(&dup, Closure::Over), expect);
    // 100 000 points.
    rope = ropes::overhand(100_000, false);
    assert_eq!(name_of_rope(&rope, Closure::Over), expect);
    // A messy random-walk rope: some answer, no panic.
    let mut x = 0.0f64;
    let walk: Vec<P3> = (0..3000)
        .map(|i| {
            x = (x * 1103.0 + 0.7).fract();
            let t = i as f64 * 0.05;
            P3::new(
                0.2 * (t * 1.3).sin() + 0.01 * x,
                0.2 * (t * 0.7).cos(),
                0.05 * (t * 2.9).sin(),
            )
        })
        .collect();
    if let Ok(g) = KnotGraph::from_centerline(&walk) {
        let id = identify(&g, Closure::Over);
        assert!(!id.name.is_empty());
    }
}

#[test]
fn pd_codes_that_are_not_knots_are_errors() {
    assert!(Diagram::from_pd(&[[1, 4, 2, 3], [3, 2, 4, 1]]).is_err());
    assert!(Diagram::from_pd(&[[1, 2, 3, 4], [1, 2, 3, 5]]).is_err());
    assert!(Diagram::from_braid(3, &[1, 2, 1, 2, 1, 2]).is_err());
}

// ---------------------------------------------------------------- shipped rope files

const SHIPPED: &[(&str, &str, &str)] = &[
    ("straight", "unknot", "unknot"),
    ("overhand_left", "3_1", "3_1"),
    ("overhand_right", "3_1*", "3_1*"),
    ("figure_eight", "4_1", "4_1"),
    ("figure_nine", "5_2", "5_2"),
    ("stevedore", "6_1", "6_1"),
    ("slip_knot", "unknot", "unknot"),
    ("bowline", "6_3", "8_20*"),
];

fn shipped_rope(name: &str) -> Vec<P3> {
    match name {
        "straight" => (0..40)
            .map(|i| P3::new(-0.4 + i as f64 * 0.02, 0.0, 0.005))
            .collect(),
        // The trefoil curve of `ropes::trefoil` has left-handed (negative) crossings.
        "overhand_left" => ropes::overhand(400, false),
        "overhand_right" => ropes::overhand(400, true),
        "figure_eight" => ropes::figure_eight_rope(500),
        "figure_nine" => ropes::braid_rope(3, &[-1, -1, -1, -2, 1, -2], 30, 0.3),
        "stevedore" => ropes::stevedore(30),
        "bowline" => ropes::bowline(400.0),
        _ => ropes::slip_knot(600),
    }
}

fn shipped_path(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/knots/ropes")
        .join(format!("{name}.json"))
}

/// Regenerates `assets/knots/ropes/*.json`:
/// `cargo test --test identify -- --ignored write_shipped_ropes`.
#[test]
#[ignore]
fn write_shipped_ropes() {
    let dir = shipped_path("x").parent().unwrap().to_path_buf();
    std::fs::create_dir_all(&dir).unwrap();
    for (name, _, _) in SHIPPED {
        let r = |v: f64| (v * 1e5).round() / 1e5;
        let pts: Vec<[f64; 3]> = shipped_rope(name)
            .iter()
            .map(|p| [r(p.x), r(p.y), r(p.z)])
            .collect();
        let doc = serde_json::json!({"centerline": pts, "diameter": 0.006});
        std::fs::write(
            shipped_path(name),
            serde_json::to_string(&doc).unwrap() + "\n",
        )
        .unwrap();
    }
}

#[test]
fn shipped_ropes_are_named_by_the_cli() {
    for (name, over, under) in SHIPPED {
        let path = shipped_path(name);
        let rope = knotwork::knot::load_rope_file(&path).unwrap();
        assert_eq!(
            &name_of_rope(&rope.centerline, Closure::Over),
            over,
            "{name}"
        );
        assert_eq!(
            &name_of_rope(&rope.centerline, Closure::Under),
            under,
            "{name}"
        );
    }
    // The command line, JSON shape.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_knotwork"))
        .args(["identify", "--json"])
        .arg(shipped_path("figure_eight"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["name"], "4_1");
    assert_eq!(v["crossings_reduced"], 4);
    assert_eq!(v["determinant"], 5);
    assert_eq!(v["alexander"], serde_json::json!([-1, 3, -1]));
    assert_eq!(
        v["jones"],
        serde_json::json!({"min_degree": -2, "coefficients": [1, -1, 1, -1, 1]})
    );
    assert_eq!(v["closure"], "over");
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), 7, "{keys:?}");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_knotwork"))
        .args(["identify", "--closure", "both", "--json"])
        .arg(shipped_path("overhand_right"))
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["over"]["name"], "3_1*");
    assert_eq!(v["under"]["closure"], "under");
    assert_eq!(v["closures_differ"], false);
    // A bad rope file is a clear error with exit code 1 or 2, not a panic.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, "[[0,0,0]]").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_knotwork"))
        .arg("identify")
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least 2"));
}

#[test]
fn bowline_closes_over_and_under_to_different_knots() {
    let rope = ropes::bowline(400.0);
    let g = KnotGraph::from_centerline(&rope).unwrap();
    assert_eq!(g.crossings.len(), 7, "{}", g.gauss_code());
    let both = identify_both(&g);
    // design.md: a bowline closes over to 6_3 and under to 8_20 (here its mirror 8_20*).
    assert_eq!(both.over.name, "6_3", "{}", both.over);
    assert_eq!(both.under.name, "8_20*", "{}", both.under);
    assert_eq!(both.over.determinant, Some(13));
    assert_eq!(both.under.determinant, Some(9));
    assert!(both.differ());
    // The same knot drawn finer, scaled and turned.
    let t = transform(&ropes::bowline(1500.0), 3.0, 0.8);
    assert_eq!(name_of_rope(&t, Closure::Over), "6_3");
    assert_eq!(name_of_rope(&t, Closure::Under), "8_20*");
}

#[test]
fn a_messy_rope_with_hundreds_of_crossings_gets_an_answer_quickly() {
    // A dense Lissajous scribble, 100 000 points: hundreds of crossings.
    let n = 100_000;
    let pts: Vec<P3> = (0..n)
        .map(|i| {
            let t = i as f64 / n as f64 * TAU;
            P3::new(
                0.3 * (7.0 * t).sin() + 0.05 * (31.0 * t).cos(),
                0.3 * (11.0 * t).cos() + 0.05 * (29.0 * t).sin(),
                0.05 + 0.02 * (13.0 * t).sin() + 0.01 * (37.0 * t).cos(),
            )
        })
        .collect();
    let g = KnotGraph::from_centerline(&pts).unwrap();
    assert!(g.crossings.len() > 100, "{}", g.crossings.len());
    let t0 = std::time::Instant::now();
    let id = identify(&g, Closure::Over);
    let secs = t0.elapsed().as_secs_f64();
    eprintln!(
        "{} crossings: {} raw, {} reduced, {} in {secs:.2} s",
        g.crossings.len(),
        id.crossings_raw,
        id.crossings_reduced,
        id.name
    );
    assert!(secs < 30.0, "{secs} s");
    assert!(id.crossings_reduced <= id.crossings_raw);
    // Nearly retracing itself: ~19 000 crossings, nearly all of them Reidemeister II pairs.
    let n = 20_000;
    let pts: Vec<P3> = (0..n)
        .map(|i| {
            let t = i as f64 / n as f64 * TAU * 0.97;
            P3::new(
                (9.0 * t).sin(),
                (10.0 * t).cos(),
                0.05 + 0.02 * (6.1 * t).sin(),
            )
        })
        .collect();
    let g = KnotGraph::from_centerline(&pts).unwrap();
    assert!(g.crossings.len() > 10_000, "{}", g.crossings.len());
    let t0 = std::time::Instant::now();
    let id = identify(&g, Closure::Over);
    assert!(t0.elapsed().as_secs_f64() < 10.0, "{:?}", t0.elapsed());
    assert!(id.crossings_reduced < 500, "{}", id.crossings_reduced);
}

#[test]
fn ends_laid_across_the_knot_on_the_closing_side_keep_the_knot() {
    // The overhand's tails are lifted and laid across the top of the knot to the far side, so
    // the closing chord crosses the knot's strands. Closing over keeps the trefoil; likewise
    // tails laid underneath with the under closure.
    for (dz, closure) in [(0.2, Closure::Over), (-0.2, Closure::Under)] {
        let knot = ropes::overhand(600, false);
        let expect = name_of_rope(&knot, Closure::Over);
        let (s, e) = (knot[0], knot[knot.len() - 1]);
        let across = |p: P3, to: (f64, f64)| -> Vec<P3> {
            (0..=40)
                .map(|k| {
                    let f = k as f64 / 40.0;
                    P3::new(p.x + (to.0 - p.x) * f, p.y + (to.1 - p.y) * f, p.z + dz)
                })
                .collect()
        };
        let mut rope: Vec<P3> = across(s, (-0.2, 0.1)).into_iter().rev().collect();
        rope.extend(&knot);
        rope.extend(across(e, (0.15, -0.2)));
        let g = KnotGraph::from_centerline(&rope).unwrap();
        assert!(g.crossings.len() > 3, "{}", g.gauss_code());
        let id = identify(&g, closure);
        assert!(
            id.crossings_raw > g.crossings.len(),
            "the chord crosses the knot"
        );
        assert_eq!(id.name, expect, "{id}");
    }
}
