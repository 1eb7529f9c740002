//! Knot identity: close the open rope, simplify its diagram, compute exact invariants and
//! name the knot from a table (design.md, "Knot identity").
//!
//! Every tying run ends by calling [`identify`] on the observed knot graph: the rope is closed
//! by an arc over everything (or under, [`Closure`]), reduced by Reidemeister I/II moves, and
//! named by its Alexander and Jones polynomials (`3_1`, `3_1*` for the mirror, `unknot`,
//! `3_1#3_1`, or `unknown`). See `table` for the chirality convention.

mod closure;
mod invariants;
mod pd;
mod poly;
mod reduce;
mod table;

pub use closure::{Closure, close};
pub use invariants::{MAX_CROSSINGS, alexander, determinant, jones, kauffman_bracket};
pub use pd::{Diagram, PdError, Xing};
pub use poly::Laurent;
pub use reduce::simplify;
pub use table::{BRAIDS, TableKnot, lookup, table};

use crate::knot::KnotGraph;

/// A Jones polynomial as `Σ coefficients[k] · t^(min_degree + k)`.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct JonesPolynomial {
    pub min_degree: i32,
    pub coefficients: Vec<i64>,
}

/// What a rope's closed diagram is.
#[derive(Clone, Debug, PartialEq)]
pub struct Identification {
    /// `unknot`, a table name (`4_1`, `3_1*` for a mirror), a sum (`3_1#3_1*`) or `unknown`.
    pub name: String,
    /// Which closure made the diagram.
    pub closure: Closure,
    /// Crossings of the closed diagram before simplification (rope crossings + closing arc).
    pub crossings_raw: usize,
    /// Crossings after Reidemeister I/II simplification.
    pub crossings_reduced: usize,
    /// |Δ(−1)|; `None` when the diagram was too large to compute (see [`MAX_CROSSINGS`]).
    pub determinant: Option<u64>,
    /// Normalised Alexander polynomial, coefficients from the lowest power (symmetric, so
    /// the lowest power is −(len−1)/2).
    pub alexander: Option<Vec<i64>>,
    pub jones: Option<JonesPolynomial>,
    /// Writhe of the simplified diagram.
    pub writhe: i32,
    /// The simplified diagram (its PD code via [`Diagram::pd_code`]).
    pub diagram: Diagram,
}

impl Identification {
    /// The JSON document of `knotwork identify --json` (docs/formats.md): `name`,
    /// `crossings_raw`, `crossings_reduced`, `determinant`, `alexander`, `jones`, `closure`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "name": self.name,
            "crossings_raw": self.crossings_raw,
            "crossings_reduced": self.crossings_reduced,
            "determinant": self.determinant,
            "alexander": self.alexander,
            "jones": self.jones,
            "closure": self.closure.as_str(),
        })
    }

    /// Whether the knot was named (anything but `unknown`).
    pub fn is_known(&self) -> bool {
        self.name != "unknown"
    }
}

impl std::fmt::Display for Identification {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "knot: {} (closure {})", self.name, self.closure.as_str())?;
        writeln!(
            f,
            "crossings: {} raw, {} after Reidemeister I/II",
            self.crossings_raw, self.crossings_reduced
        )?;
        writeln!(f, "writhe: {}", self.writhe)?;
        let show = |v: &Option<Vec<i64>>, min: i32| {
            v.as_ref()
                .map(|c| Laurent::new(min, c.iter().map(|&x| x as i128).collect()).display("t"))
                .unwrap_or_else(|| "not computed (diagram too large)".into())
        };
        let amin = self
            .alexander
            .as_ref()
            .map(|a| -((a.len() as i32 - 1) / 2))
            .unwrap_or(0);
        writeln!(f, "alexander: {}", show(&self.alexander, amin))?;
        match &self.jones {
            Some(j) => writeln!(
                f,
                "jones: {}",
                show(&Some(j.coefficients.clone()), j.min_degree)
            )?,
            None => writeln!(f, "jones: not computed (diagram too large)")?,
        }
        match self.determinant {
            Some(d) => writeln!(f, "determinant: {d}")?,
            None => writeln!(f, "determinant: not computed")?,
        }
        write!(f, "simplified diagram: {}", self.diagram)
    }
}

fn to_i64(p: &Laurent) -> Option<Vec<i64>> {
    p.coefficients()
        .iter()
        .map(|&c| i64::try_from(c).ok())
        .collect()
}

/// Identifies a closed knot diagram: simplifies it, computes its invariants, names it.
pub fn identify_diagram(d: &Diagram, closure: Closure) -> Identification {
    let reduced = simplify(d);
    let alex = alexander(&reduced);
    let jones_p = jones(&reduced);
    let name = match (&alex, &jones_p) {
        (Some(a), Some(j)) => lookup(a, j).unwrap_or_else(|| "unknown".into()),
        _ => "unknown".into(),
    };
    Identification {
        name,
        closure,
        crossings_raw: d.len(),
        crossings_reduced: reduced.len(),
        determinant: alex.as_ref().and_then(determinant),
        alexander: alex.as_ref().and_then(to_i64),
        jones: jones_p.as_ref().and_then(|j| {
            Some(JonesPolynomial {
                min_degree: j.min_degree(),
                coefficients: to_i64(j)?,
            })
        }),
        writhe: reduced.writhe(),
        diagram: reduced,
    }
}

/// Identifies the knot in an open rope: closes it (`closure`), simplifies, names it.
///
/// Never fails: a diagram too large for exact invariants (more than [`MAX_CROSSINGS`]
/// crossings after simplification) is named `unknown` with its invariants `None`.
pub fn identify(graph: &KnotGraph, closure: Closure) -> Identification {
    match close(graph, closure) {
        Ok((d, _)) => identify_diagram(&d, closure),
        // The graph's passages always pair up, so this is unreachable in practice; report it
        // as an unnamed knot rather than panic.
        Err(_) => Identification {
            name: "unknown".into(),
            closure,
            crossings_raw: graph.crossings.len(),
            crossings_reduced: graph.crossings.len(),
            determinant: None,
            alexander: None,
            jones: None,
            writhe: 0,
            diagram: Diagram::default(),
        },
    }
}

/// Both closures. When the names differ, the rope's ends are tucked inside the knot (a
/// bowline's tail lies in its eye) and the closure must be stated with the name.
#[derive(Clone, Debug, PartialEq)]
pub struct BothClosures {
    pub over: Identification,
    pub under: Identification,
}

impl BothClosures {
    /// Whether the two closures name different knots.
    pub fn differ(&self) -> bool {
        self.over.name != self.under.name
            || self.over.jones != self.under.jones
            || self.over.alexander != self.under.alexander
    }

    /// `{"over": {...}, "under": {...}, "closures_differ": bool}`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "over": self.over.to_json(),
            "under": self.under.to_json(),
            "closures_differ": self.differ(),
        })
    }
}

/// Identifies the rope with both closures.
pub fn identify_both(graph: &KnotGraph) -> BothClosures {
    BothClosures {
        over: identify(graph, Closure::Over),
        under: identify(graph, Closure::Under),
    }
}
