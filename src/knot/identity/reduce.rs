//! Reidemeister I and II simplification of a diagram.
//!
//! A rope's raw diagram is full of kinks (R1) and of strands lying across each other without
//! linking (R2 bigons); removing them shrinks the diagram a tying run produces (often dozens of
//! crossings) toward its crossing number, which keeps the invariants cheap. The moves never
//! change the knot, so they are safe to apply greedily until none applies.

use super::pd::{Diagram, Xing};

/// Applies R1 and R2 moves until neither applies. Returns the simplified diagram.
///
/// A worklist of crossings to re-examine, with edge labels merged in a union-find rather than
/// rewritten, so a raw diagram of thousands of crossings simplifies in O(n log n) moves' work.
pub fn simplify(d: &Diagram) -> Diagram {
    let mut s = Simplifier::new(d);
    s.run();
    s.finish()
}

struct Simplifier {
    xs: Vec<Xing>,
    alive: Vec<bool>,
    parent: Vec<u32>,
    /// For each root label: the crossings touching it (possibly dead ones).
    at: Vec<Vec<usize>>,
    queue: Vec<usize>,
    queued: Vec<bool>,
}

impl Simplifier {
    fn new(d: &Diagram) -> Self {
        let max = d
            .crossings
            .iter()
            .flat_map(|x| [x.ui, x.uo, x.oi, x.oo])
            .max()
            .map_or(0, |m| m as usize + 1);
        let mut at = vec![Vec::new(); max];
        for (i, x) in d.crossings.iter().enumerate() {
            for l in [x.ui, x.uo, x.oi, x.oo] {
                at[l as usize].push(i);
            }
        }
        let n = d.crossings.len();
        Simplifier {
            xs: d.crossings.clone(),
            alive: vec![true; n],
            parent: (0..max as u32).collect(),
            at,
            queue: (0..n).rev().collect(),
            queued: vec![true; n],
        }
    }

    fn find(&mut self, mut l: u32) -> u32 {
        while self.parent[l as usize] != l {
            let g = self.parent[self.parent[l as usize] as usize];
            self.parent[l as usize] = g;
            l = g;
        }
        l
    }

    /// Merges two labels' edges into one; re-examines every crossing on it.
    fn union(&mut self, a: u32, b: u32) {
        let (mut ra, mut rb) = (self.find(a), self.find(b));
        if ra == rb {
            return;
        }
        if self.at[ra as usize].len() < self.at[rb as usize].len() {
            std::mem::swap(&mut ra, &mut rb);
        }
        self.parent[rb as usize] = ra;
        let moved = std::mem::take(&mut self.at[rb as usize]);
        self.at[ra as usize].extend(moved);
        self.touch(ra);
    }

    fn touch(&mut self, root: u32) {
        let list: Vec<usize> = self.at[root as usize].clone();
        for c in list {
            if self.alive[c] && !self.queued[c] {
                self.queued[c] = true;
                self.queue.push(c);
            }
        }
    }

    fn pd(&mut self, c: usize) -> [u32; 4] {
        let p = self.xs[c].pd();
        [
            self.find(p[0]),
            self.find(p[1]),
            self.find(p[2]),
            self.find(p[3]),
        ]
    }

    fn run(&mut self) {
        while let Some(c) = self.queue.pop() {
            self.queued[c] = false;
            if !self.alive[c] {
                continue;
            }
            if !self.kink(c) {
                self.bigon(c);
            }
        }
    }

    /// R1: two adjacent PD slots carry the same edge (a loop with nothing on it).
    fn kink(&mut self, c: usize) -> bool {
        let p = self.pd(c);
        for s in 0..4 {
            if p[s] == p[(s + 1) % 4] {
                let (x, y) = (p[(s + 2) % 4], p[(s + 3) % 4]);
                self.alive[c] = false;
                self.union(x, y);
                let r = self.find(x);
                self.touch(r);
                return true;
            }
        }
        false
    }

    /// R2: crossings P and Q joined by `e` (an over edge at both) and `f` (an under edge at
    /// both) bounding a bigon face. Walking a face boundary turns to the next slot
    /// counterclockwise at every corner, so the face test is `e → f` at P and `f → e` at Q
    /// (or the reverse).
    fn bigon(&mut self, pi: usize) -> bool {
        let p = self.pd(pi);
        for sp in [1usize, 3] {
            let e = p[sp];
            let others: Vec<usize> = self.at[e as usize]
                .iter()
                .copied()
                .filter(|&q| q != pi && self.alive[q])
                .collect();
            for qi in others {
                let q = self.pd(qi);
                let Some(sq) = [1usize, 3].into_iter().find(|&t| q[t] == e) else {
                    continue;
                };
                for tp in [0usize, 2] {
                    let f = p[tp];
                    if f == e {
                        continue;
                    }
                    let Some(tq) = [0usize, 2].into_iter().find(|&t| q[t] == f) else {
                        continue;
                    };
                    let bigon = ((sp + 1) % 4 == tp && (tq + 1) % 4 == sq)
                        || ((tp + 1) % 4 == sp && (sq + 1) % 4 == tq);
                    if !bigon {
                        continue;
                    }
                    let (e1, e2) = (p[(sp + 2) % 4], q[(sq + 2) % 4]);
                    let (f1, f2) = (p[(tp + 2) % 4], q[(tq + 2) % 4]);
                    self.alive[pi] = false;
                    self.alive[qi] = false;
                    self.union(e1, e2);
                    self.union(f1, f2);
                    let (r1, r2) = (self.find(e1), self.find(f1));
                    self.touch(r1);
                    self.touch(r2);
                    return true;
                }
            }
        }
        false
    }

    fn finish(mut self) -> Diagram {
        let mut crossings = Vec::new();
        for c in 0..self.xs.len() {
            if self.alive[c] {
                let x = self.xs[c];
                crossings.push(Xing {
                    ui: self.find(x.ui),
                    uo: self.find(x.uo),
                    oi: self.find(x.oi),
                    oo: self.find(x.oo),
                    sign: x.sign,
                });
            }
        }
        Diagram { crossings }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinks_and_bigons_go_away() {
        // Trefoil with an extra σ2 σ2⁻¹ bigon and a stabilisation kink.
        let d = Diagram::from_braid(4, &[1, 1, 1, 2, -2, 2, 3]).unwrap();
        assert_eq!(d.len(), 7);
        let r = simplify(&d);
        assert_eq!(r.len(), 3, "{r}");
        assert_eq!(r.writhe(), 3);
        // A diagram of the unknot: σ1 σ2⁻¹ on three strands.
        assert!(simplify(&Diagram::from_braid(3, &[1, -2]).unwrap()).is_empty());
        // Alternating diagrams are already reduced.
        let f8 = Diagram::from_braid(3, &[1, -2, 1, -2]).unwrap();
        assert_eq!(simplify(&f8).len(), 4);
    }
}
