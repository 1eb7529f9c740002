//! Oriented planar diagrams of a knot, and the PD code of the KnotTheory convention.
//!
//! A crossing is kept with its orientation (which edge comes in and goes out on each strand)
//! and its sign, so that moves and invariants never have to re-derive the over strand's
//! direction from label arithmetic. The PD 4-tuple is derived: it starts at the incoming under
//! edge and runs counterclockwise, so a positive crossing is `[ui, oo, uo, oi]` and a negative
//! one `[ui, oi, uo, oo]` (sign +1 = right-handed: the under strand runs counterclockwise of the
//! over strand, as in `knot::graph`).

use std::collections::HashMap;
use std::fmt;

/// One crossing: edge labels of the incoming/outgoing under and over strands, and its sign.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Xing {
    pub ui: u32,
    pub uo: u32,
    pub oi: u32,
    pub oo: u32,
    /// +1 right-handed, −1 left-handed.
    pub sign: i8,
}

impl Xing {
    /// The PD 4-tuple: from the incoming under edge, counterclockwise.
    pub fn pd(&self) -> [u32; 4] {
        if self.sign > 0 {
            [self.ui, self.oo, self.uo, self.oi]
        } else {
            [self.ui, self.oi, self.uo, self.oo]
        }
    }

    fn relabel(&mut self, from: u32, to: u32) {
        for e in [&mut self.ui, &mut self.uo, &mut self.oi, &mut self.oo] {
            if *e == from {
                *e = to;
            }
        }
    }
}

/// A knot diagram: crossings with oriented edge labels. Every label occurs exactly twice
/// (once incoming, once outgoing) and the edges form one closed loop; no crossings = unknot.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Diagram {
    pub crossings: Vec<Xing>,
}

/// Why a PD code, braid or Gauss code is not a knot diagram.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PdError {
    #[error("edge label {0} occurs {1} time(s); every edge joins exactly two crossing slots")]
    LabelCount(i64, usize),
    #[error("the diagram has more than one component (a link, not a knot)")]
    NotAKnot,
    #[error("the strand orientations are inconsistent at crossing {0}")]
    Inconsistent(usize),
    #[error("braid generator {0} is out of range for {1} strands")]
    BadGenerator(i32, usize),
    #[error("Gauss code: {0}")]
    Gauss(String),
}

impl Diagram {
    /// Number of crossings.
    pub fn len(&self) -> usize {
        self.crossings.len()
    }

    pub fn is_empty(&self) -> bool {
        self.crossings.is_empty()
    }

    /// The writhe: the sum of crossing signs.
    pub fn writhe(&self) -> i32 {
        self.crossings.iter().map(|x| x.sign as i32).sum()
    }

    /// The PD code, labels renumbered 1..2n along the orientation (the first crossing's
    /// incoming under edge is 1).
    pub fn pd_code(&self) -> Vec<[u32; 4]> {
        self.canonical().crossings.iter().map(|x| x.pd()).collect()
    }

    /// The mirror image: every crossing's over and under strands swap.
    pub fn mirror(&self) -> Diagram {
        Diagram {
            crossings: self
                .crossings
                .iter()
                .map(|x| Xing {
                    ui: x.oi,
                    uo: x.oo,
                    oi: x.ui,
                    oo: x.uo,
                    sign: -x.sign,
                })
                .collect(),
        }
    }

    /// Replaces edge label `from` by `to` everywhere.
    pub(crate) fn relabel(&mut self, from: u32, to: u32) {
        for x in &mut self.crossings {
            x.relabel(from, to);
        }
    }

    /// The same diagram with labels 1..2n in the order met along the orientation.
    pub fn canonical(&self) -> Diagram {
        if self.crossings.is_empty() {
            return Diagram::default();
        }
        // Where each label comes in: crossing index and whether on the under strand.
        let mut head: HashMap<u32, (usize, bool)> = HashMap::new();
        for (i, x) in self.crossings.iter().enumerate() {
            head.insert(x.ui, (i, true));
            head.insert(x.oi, (i, false));
        }
        let mut map: HashMap<u32, u32> = HashMap::new();
        let start = self.crossings[0].ui;
        let mut e = start;
        let mut next = 1u32;
        while !map.contains_key(&e) {
            map.insert(e, next);
            next += 1;
            let Some(&(i, under)) = head.get(&e) else {
                break;
            };
            let x = &self.crossings[i];
            e = if under { x.uo } else { x.oo };
        }
        let m = |e: u32| map.get(&e).copied().unwrap_or(0);
        Diagram {
            crossings: self
                .crossings
                .iter()
                .map(|x| Xing {
                    ui: m(x.ui),
                    uo: m(x.uo),
                    oi: m(x.oi),
                    oo: m(x.oo),
                    sign: x.sign,
                })
                .collect(),
        }
    }

    /// Reads a PD code in the KnotTheory / Knot Atlas convention: `X[a,b,c,d]` starts at the
    /// incoming under edge and runs counterclockwise. The over strand's direction is found by
    /// walking the knot from an under passage, so labels need not be consecutive.
    pub fn from_pd(code: &[[i64; 4]]) -> Result<Diagram, PdError> {
        let n = code.len();
        if n == 0 {
            return Ok(Diagram::default());
        }
        let mut occ: HashMap<i64, Vec<(usize, usize)>> = HashMap::new();
        for (i, x) in code.iter().enumerate() {
            for (s, &l) in x.iter().enumerate() {
                occ.entry(l).or_default().push((i, s));
            }
        }
        for (&l, v) in &occ {
            if v.len() != 2 {
                return Err(PdError::LabelCount(l, v.len()));
            }
        }
        let other = |i: usize, s: usize| -> (usize, usize) {
            let v = &occ[&code[i][s]];
            if v[0] == (i, s) { v[1] } else { v[0] }
        };
        // over_in[i] = slot (1 or 3) where the over strand enters crossing i.
        let mut over_in: Vec<Option<usize>> = vec![None; n];
        let mut under_seen = vec![false; n];
        under_seen[0] = true;
        // Walk: leave crossing 0 by its outgoing under slot 2 until back at its slot 0.
        let (mut i, mut s) = (0usize, 2usize);
        let mut steps = 0;
        loop {
            let (j, t) = other(i, s);
            steps += 1;
            if (j, t) == (0, 0) {
                break;
            }
            if steps > 2 * n {
                return Err(PdError::NotAKnot);
            }
            match t {
                0 if under_seen[j] => return Err(PdError::NotAKnot),
                0 => under_seen[j] = true,
                2 => return Err(PdError::Inconsistent(j + 1)),
                _ if over_in[j].is_some() => return Err(PdError::NotAKnot),
                _ => over_in[j] = Some(t),
            }
            i = j;
            s = (t + 2) % 4;
        }
        if steps != 2 * n || under_seen.iter().any(|u| !u) || over_in.iter().any(|o| o.is_none()) {
            return Err(PdError::NotAKnot);
        }
        // Labels to u32 densely.
        let mut ids: HashMap<i64, u32> = HashMap::new();
        let mut id = |l: i64| {
            let k = ids.len() as u32;
            *ids.entry(l).or_insert(k)
        };
        let mut crossings = Vec::with_capacity(n);
        for (i, x) in code.iter().enumerate() {
            let l: Vec<u32> = x.iter().map(|&v| id(v)).collect();
            let positive = over_in[i] == Some(3);
            crossings.push(if positive {
                Xing {
                    ui: l[0],
                    oo: l[1],
                    uo: l[2],
                    oi: l[3],
                    sign: 1,
                }
            } else {
                Xing {
                    ui: l[0],
                    oi: l[1],
                    uo: l[2],
                    oo: l[3],
                    sign: -1,
                }
            });
        }
        Ok(Diagram { crossings })
    }

    /// The closure of a braid on `strands` strands; generator `i` (1-based) is the positive
    /// crossing of strands `i` and `i + 1` (with strands running up the page, the strand coming
    /// from the left passes over), `-i` its inverse.
    pub fn from_braid(strands: usize, word: &[i32]) -> Result<Diagram, PdError> {
        if strands == 0 {
            return Err(PdError::NotAKnot);
        }
        let mut cur: Vec<u32> = (0..strands as u32).collect();
        let mut perm: Vec<usize> = (0..strands).collect();
        let mut next = strands as u32;
        let mut crossings = Vec::with_capacity(word.len());
        for &g in word {
            let i = g.unsigned_abs() as usize;
            if i == 0 || i >= strands {
                return Err(PdError::BadGenerator(g, strands));
            }
            let p = i - 1;
            let (a, b) = (cur[p], cur[p + 1]);
            let (x, y) = (next, next + 1);
            next += 2;
            // Left strand a → x (moves right), right strand b → y (moves left).
            crossings.push(if g > 0 {
                Xing {
                    ui: b,
                    uo: y,
                    oi: a,
                    oo: x,
                    sign: 1,
                }
            } else {
                Xing {
                    ui: a,
                    uo: x,
                    oi: b,
                    oo: y,
                    sign: -1,
                }
            });
            cur[p] = y;
            cur[p + 1] = x;
            perm.swap(p, p + 1);
        }
        // One component iff the permutation is a single cycle.
        let mut seen = vec![false; strands];
        let mut k = 0;
        let mut len = 0;
        while !seen[k] {
            seen[k] = true;
            len += 1;
            k = perm[k];
        }
        if len != strands {
            return Err(PdError::NotAKnot);
        }
        let mut d = Diagram { crossings };
        for (p, &l) in cur.iter().enumerate() {
            if l != p as u32 {
                d.relabel(l, p as u32);
            }
        }
        Ok(d)
    }

    /// From a closed signed Gauss code: every passage in order around the knot as
    /// `(crossing id, over?, sign)`; each id must occur once over and once under with the
    /// same sign.
    pub fn from_gauss(passages: &[(usize, bool, i8)]) -> Result<Diagram, PdError> {
        let m = passages.len();
        let mut at: HashMap<usize, (Option<usize>, Option<usize>, i8)> = HashMap::new();
        for (k, &(id, over, sign)) in passages.iter().enumerate() {
            let e = at.entry(id).or_insert((None, None, sign));
            if e.2 != sign {
                return Err(PdError::Gauss(format!("crossing {id} has two signs")));
            }
            let slot = if over { &mut e.0 } else { &mut e.1 };
            if slot.replace(k).is_some() {
                return Err(PdError::Gauss(format!(
                    "crossing {id} is passed {} twice",
                    if over { "over" } else { "under" }
                )));
            }
        }
        let mut ids: Vec<_> = at.into_iter().collect();
        ids.sort_by_key(|(id, _)| *id);
        let mut crossings = Vec::with_capacity(ids.len());
        for (id, (o, u, sign)) in ids {
            let (Some(o), Some(u)) = (o, u) else {
                return Err(PdError::Gauss(format!("crossing {id} is passed only once")));
            };
            let nx = |k: usize| ((k + 1) % m) as u32;
            crossings.push(Xing {
                ui: u as u32,
                uo: nx(u),
                oi: o as u32,
                oo: nx(o),
                sign: if sign > 0 { 1 } else { -1 },
            });
        }
        Ok(Diagram { crossings })
    }
}

impl fmt::Display for Diagram {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self
            .pd_code()
            .iter()
            .map(|x| format!("X[{},{},{},{}]", x[0], x[1], x[2], x[3]))
            .collect();
        write!(f, "PD[{}]", parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trefoil_pd_round_trips_with_signs() {
        let d = Diagram::from_pd(&[[1, 5, 2, 4], [3, 1, 4, 6], [5, 3, 6, 2]]).unwrap();
        assert!(d.crossings.iter().all(|x| x.sign == 1));
        assert_eq!(d.writhe(), 3);
        let again: Vec<[i64; 4]> = d.pd_code().iter().map(|x| x.map(|v| v as i64)).collect();
        assert_eq!(Diagram::from_pd(&again).unwrap().writhe(), 3);
        assert_eq!(d.mirror().writhe(), -3);
    }

    #[test]
    fn bad_codes_are_errors() {
        assert!(matches!(
            Diagram::from_pd(&[[1, 2, 3, 4]]),
            Err(PdError::LabelCount(..))
        ));
        // Hopf link: two components.
        assert_eq!(
            Diagram::from_pd(&[[1, 4, 2, 3], [3, 2, 4, 1]]),
            Err(PdError::NotAKnot)
        );
        assert_eq!(Diagram::from_braid(2, &[1, 1]), Err(PdError::NotAKnot));
        assert!(Diagram::from_braid(2, &[2]).is_err());
        assert!(Diagram::from_braid(0, &[]).is_err());
        assert!(Diagram::from_braid(1, &[]).unwrap().is_empty());
    }

    #[test]
    fn braid_and_gauss_agree_on_the_trefoil() {
        let b = Diagram::from_braid(2, &[1, 1, 1]).unwrap();
        assert_eq!(b.writhe(), 3);
        let g = Diagram::from_gauss(&[
            (1, true, 1),
            (2, false, 1),
            (3, true, 1),
            (1, false, 1),
            (2, true, 1),
            (3, false, 1),
        ])
        .unwrap();
        assert_eq!(g.writhe(), 3);
    }
}
