//! Reidemeister I and II simplification of a diagram.
//!
//! A rope's raw diagram is full of kinks (R1) and of strands lying across each other without
//! linking (R2 bigons); removing them shrinks the diagram a tying run produces (often dozens of
//! crossings) toward its crossing number, which keeps the invariants cheap. The moves never
//! change the knot, so they are safe to apply greedily until none applies.

use super::pd::Diagram;

/// Applies R1 and R2 moves until neither applies. Returns the simplified diagram.
pub fn simplify(d: &Diagram) -> Diagram {
    let mut d = d.clone();
    loop {
        if remove_kink(&mut d) {
            continue;
        }
        if remove_bigon(&mut d) {
            continue;
        }
        return d;
    }
}

/// One R1 move: a crossing two of whose adjacent PD slots carry the same edge (a loop that
/// leaves and re-enters the crossing with nothing on it).
fn remove_kink(d: &mut Diagram) -> bool {
    for k in 0..d.crossings.len() {
        let p = d.crossings[k].pd();
        for s in 0..4 {
            if p[s] == p[(s + 1) % 4] {
                let (x, y) = (p[(s + 2) % 4], p[(s + 3) % 4]);
                d.crossings.swap_remove(k);
                if x != y {
                    d.relabel(y, x);
                }
                return true;
            }
        }
    }
    false
}

/// One R2 move: crossings P and Q joined by edges `e` (an over edge at both) and `f` (an under
/// edge at both) that bound a bigon face. The face test: walking a face boundary turns to the
/// next slot counterclockwise at every corner, so `e → f` at P and `f → e` at Q (or the reverse).
fn remove_bigon(d: &mut Diagram) -> bool {
    let n = d.crossings.len();
    for pi in 0..n {
        let p = d.crossings[pi].pd();
        for qi in pi + 1..n {
            let q = d.crossings[qi].pd();
            for sp in [1usize, 3] {
                let e = p[sp];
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
                    let (mut f1, mut f2) = (p[(tp + 2) % 4], q[(tq + 2) % 4]);
                    d.crossings.swap_remove(qi);
                    d.crossings.swap_remove(pi);
                    if e1 != e2 {
                        d.relabel(e2, e1);
                        if f1 == e2 {
                            f1 = e1;
                        }
                        if f2 == e2 {
                            f2 = e1;
                        }
                    }
                    if f1 != f2 {
                        d.relabel(f2, f1);
                    }
                    return true;
                }
            }
        }
    }
    false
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
