//! Candidate realisations of a segment-level statement on the rope as it lies.
//!
//! A statement is done in *phases*, each one grasp, one or two moves and a drop, realised at
//! its own look at the rope: `cross over` is one phase (carry the end across the segment);
//! `cross under` is the paper's three (bring the end beside the segment, lift the segment over
//! the end, pull the end on under it); preparation and `extend` are one each. For a phase, this
//! module proposes candidates (where on the segment to cross, how far from the tip to hold the
//! end, how far past to lay it, which way round to swing), every one written as ordinary
//! parametric commands bound to the observed graph; `interpret` predicts them all and runs the
//! best.

use crate::geometry::{P2, V2, heading, top, unit};
use crate::knot::KnotGraph;
use crate::lang::parametric::{Command, Direction, SegmentPosition};
use crate::lang::segment::{Amount, Curve, Layer, Sharpness, Side};
use crate::motion::{Bound, bind, synthesize_move};

/// The central box of the working area: preparation lays the rope's worked part deep inside
/// it (`cell::reach` checks the arm reaches all of it; `docs/reach.png` shows it).
pub use crate::cell::reach::{REACH_X, REACH_Y_MAX, REACH_Y_MIN};

/// Whether a table point lies where the arm works: reached at every wrist yaw from a grasp's
/// height to the highest carry, 3 cm inside the edge of what it reaches
/// (`cell::reach::WorkingArea`; `docs/reach.png`).
pub fn in_reach(p: &P2) -> bool {
    crate::cell::reach::WorkingArea::of_cell().contains(p)
}

/// Whether a table point lies in the camera's view with a margin: candidates beyond it are not
/// proposed (the planner refuses what the arm cannot reach on its own).
fn in_view(p: &P2) -> bool {
    p.x.abs() <= 0.44 && p.y.abs() <= 0.33
}

/// What a phase is for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PhaseKind {
    /// Draw the free end into the middle of the working area.
    Prepare,
    /// Carry the end over segment `target`, coming from the `from` side (one phase).
    CrossOver { from: Side, target: usize },
    /// Cross under, step 1: lay the end beside `target` on the `from` side, pointing at it.
    UnderApproach { from: Side, target: usize },
    /// Cross under, step 2: lift `target` over the end lying beside it.
    UnderLift { from: Side, target: usize },
    /// Cross under, step 3: pull the end on, out past `target` on the other side.
    UnderPull { from: Side, target: usize },
    /// Draw the end on, out of the crossing it just made, until the rope beyond that crossing
    /// is `fraction` of the rope (what the statements still to come need): the loop behind
    /// the crossing shrinks as its rope is drawn through. `toward` is the segment the next
    /// statement crosses, if one does: the end is also tried drawn round to point at it.
    Lengthen {
        fraction: f64,
        toward: Option<usize>,
    },
    /// Lengthen and shape the last segment.
    Extend {
        amount: Amount,
        curving: Option<Curve>,
    },
}

impl PhaseKind {
    /// In words, for progress and failure reports.
    pub fn describe(&self) -> String {
        match self {
            PhaseKind::Prepare => "prepare: draw the free end into the working area".into(),
            PhaseKind::CrossOver { target, .. } => {
                format!("carry the end over segment {target}")
            }
            PhaseKind::UnderApproach { target, .. } => {
                format!("lay the end beside segment {target}")
            }
            PhaseKind::UnderLift { target, .. } => {
                format!("lift segment {target} over the end")
            }
            PhaseKind::UnderPull { target, .. } => {
                format!("pull the end on under segment {target}")
            }
            PhaseKind::Lengthen { .. } => "draw the end on for the rope still needed".into(),
            PhaseKind::Extend { .. } => "extend the last segment".into(),
        }
    }
}

/// The phases of a cross statement; `tail` is the fraction of the rope the statements still to
/// come need beyond the end's new crossing.
pub fn cross_phases(
    layer: Layer,
    from: Side,
    target: usize,
    tail: f64,
    toward: Option<usize>,
) -> Vec<PhaseKind> {
    let mut v = match layer {
        Layer::Over => vec![PhaseKind::CrossOver { from, target }],
        Layer::Under => vec![
            PhaseKind::UnderApproach { from, target },
            PhaseKind::UnderLift { from, target },
            PhaseKind::UnderPull { from, target },
        ],
    };
    v.push(PhaseKind::Lengthen {
        fraction: tail,
        toward,
    });
    v
}

/// How much rope lies beyond the last crossing, and how much should (m).
pub fn tail_and_need(graph: &KnotGraph, fraction: f64) -> (f64, f64) {
    let tail = if graph.crossings.is_empty() {
        graph.centerline.length()
    } else {
        graph.segments.last().map_or(0.0, |s| s.length())
    };
    (tail, fraction * graph.centerline.length())
}

/// The most the end is drawn on in one lengthening (m).
pub const MAX_LENGTHEN_M: f64 = 0.12;

fn lengthen(graph: &KnotGraph, fraction: f64, toward: Option<usize>) -> Vec<Candidate> {
    let mut out = Vec::new();
    let (tail, need) = tail_and_need(graph, fraction);
    let short = need - tail;
    if short <= 0.0 || graph.crossings.is_empty() {
        return out;
    }
    let Some(last) = graph.segments.last() else {
        return out;
    };
    let tip = top(&graph.free_end());
    let from = top(&last.contour.points()[0]);
    let Some(dir) = (tip - from).try_normalize(1e-6) else {
        return out;
    };
    // Every centimetre drawn on comes out of the loops behind the crossing: a long draw pulls
    // a loop small enough to flip out (seen drawing 20-25 cm through one).
    let mut pulls: Vec<f64> = [0.6, 1.0, 1.3]
        .iter()
        .map(|a| (short * a).clamp(0.02, MAX_LENGTHEN_M))
        .collect();
    pulls.dedup_by(|a, b| (*a - *b).abs() < 0.005);
    for back in [0.02, 0.035, 0.06] {
        let Some(g) = grasp_end(graph, back) else {
            continue;
        };
        for &pull in &pulls {
            for turn in [0.0f64, 0.35, -0.35] {
                let d = unit(heading(&dir) + turn);
                let goal = tip + d * pull;
                let dest = goal - d * back;
                if !in_view(&dest) {
                    continue;
                }
                if let Some(cmds) = moves_through(graph, &g, &[(dest, heading(&d), 0.0)]) {
                    out.push(Candidate {
                        commands: cmds,
                        choice: format!(
                            "draw the end {:.0} cm on at {:+.0}°, held {:.0} cm back",
                            pull * 100.0,
                            turn.to_degrees(),
                            back * 100.0
                        ),
                        tip_goal: Some(goal),
                        carry_height: None,
                    });
                }
            }
            // Drawn round to point at the segment the next statement crosses, from the
            // crossing it leaves: an end left pointing away from it must later be swung
            // round, dragging what lies by its crossing (seen pulling the figure eight's
            // loop out when the end was carried back over it).
            let Some(seg) = toward else { continue };
            for p in [0.25, 0.5, 0.75] {
                let Some(aim) = on_segment(graph, seg, p) else {
                    continue;
                };
                let Some(a) = (aim.point - from).try_normalize(1e-6) else {
                    continue;
                };
                // Short of the segment, with the rope between curving gently.
                let reach = (0.7 * (tail + pull)).min(0.75 * (aim.point - from).norm());
                let goal = from + a * reach;
                let dest = goal - a * back;
                if !in_view(&dest) || (goal - tip).norm() < 0.03 {
                    continue;
                }
                for exc in [0.0, 0.3, -0.3] {
                    if let Some(cmds) = moves_through(graph, &g, &[(dest, heading(&a), exc)]) {
                        out.push(Candidate {
                            commands: cmds,
                            choice: format!(
                                "draw the end round toward {p:.2} of segment {seg}, {:.0} cm from its crossing, held {:.0} cm back, swing {exc:+.1}",
                                reach * 100.0,
                                back * 100.0
                            ),
                            tip_goal: Some(goal),
                            carry_height: None,
                        });
                    }
                }
            }
        }
    }
    out
}

/// One candidate: parametric commands (grasp … drop) and the choices behind them in words.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    pub commands: Vec<Command>,
    pub choice: String,
    /// Where the phase means the tip to end up (for scoring), when it says.
    pub tip_goal: Option<P2>,
    /// Carry height for this candidate's moves (m), when not the planner's default: higher,
    /// less of the carried rope drags over the strand it crosses.
    pub carry_height: Option<f64>,
}

/// A point of segment `seg` at proportion `p`, with the rope's heading there.
struct OnSegment {
    point: P2,
    heading: f64,
    arc: f64,
}

/// How far a ray from `from` along `dir` runs before it comes within `clear` of the rope,
/// ignoring the rope between arc lengths `skip.0` and `skip.1` (the strand it starts on) and
/// beyond `moving` (the rope the hand will carry); at most `limit`.
fn free_run(
    graph: &KnotGraph,
    from: P2,
    dir: V2,
    skip: (f64, f64),
    moving: f64,
    clear: f64,
    limit: f64,
) -> f64 {
    let pts = graph.centerline.points();
    let cum = graph.centerline.cumulative();
    let step = 0.004;
    let mut d = step;
    while d < limit {
        let q = from + dir * d;
        let hit = pts.iter().zip(cum).any(|(p, s)| {
            (*s < skip.0 || *s > skip.1) && *s < moving && (top(p) - q).norm() < clear
        });
        if hit {
            return d;
        }
        d += step;
    }
    limit
}

fn on_segment(graph: &KnotGraph, seg: usize, p: f64) -> Option<OnSegment> {
    let pos = SegmentPosition {
        segment: seg,
        proportion: p,
    };
    match bind(&Command::Grasp(pos), graph, None) {
        Ok(Bound::Grasp(r)) => Some(OnSegment {
            point: top(&r.point),
            heading: r.orientation,
            arc: r.arc_length,
        }),
        _ => None,
    }
}

/// The left normal of a heading (for someone facing along it).
fn left_of(heading: f64) -> V2 {
    let t = unit(heading);
    V2::new(-t.y, t.x)
}

fn side_sign(s: Side) -> f64 {
    if s == Side::Left { 1.0 } else { -1.0 }
}

/// A grasp of the last segment `back` metres from the tip.
fn grasp_end(graph: &KnotGraph, back: f64) -> Option<Command> {
    let last = graph.segments.len().checked_sub(1)?;
    let len = graph.segments[last].length();
    if len < 0.02 {
        return None;
    }
    let p = (1.0 - back / len).clamp(0.15, 0.98);
    Some(Command::Grasp(SegmentPosition {
        segment: last,
        proportion: (p * 1000.0).round() / 1000.0,
    }))
}

/// Moves from the grasp along `waypoints` (destination, heading of the rope there, excursion),
/// written as parametric moves referenced to the rope (the editor's synthesis).
fn moves_through(
    graph: &KnotGraph,
    grasp: &Command,
    waypoints: &[(P2, f64, f64)],
) -> Option<Vec<Command>> {
    let Ok(b) = bind(grasp, graph, None) else {
        return None;
    };
    let mut held = b.held_after(None)?;
    let mut out = vec![*grasp];
    for (dest, h, exc) in waypoints {
        let chord = dest - held.point;
        let mid = held.point + chord * 0.5 + V2::new(-chord.y, chord.x) * *exc;
        let (mv, _) = synthesize_move(
            graph,
            &held,
            dest,
            &(dest + unit(*h) * 0.05),
            &mid,
            Direction::MinAngle,
        )
        .ok()?;
        let Ok(Bound::Move(m)) = bind(&mv, graph, Some(&held)) else {
            return None;
        };
        held = Bound::Move(m).held_after(Some(held))?;
        out.push(mv);
    }
    out.push(Command::Drop);
    Some(out)
}

/// A candidate that grasps with `grasp` and carries the held point along `path`, if every
/// waypoint is in view and the moves can be written against the graph.
fn along_path(
    graph: &KnotGraph,
    grasp: &Command,
    path: &[(P2, f64, f64)],
    choice: String,
    tip_goal: P2,
) -> Option<Candidate> {
    if path.iter().any(|(q, _, _)| !in_view(q)) {
        return None;
    }
    Some(Candidate {
        commands: moves_through(graph, grasp, path)?,
        choice,
        tip_goal: Some(tip_goal),
        carry_height: None,
    })
}

/// Candidates for undoing an attempt that went wrong: take the rope at the point nearest where
/// the attempt laid it down and carry it back the way it came, to where it was grasped.
/// `before` is the graph the attempt's commands were bound to; `now` the rope as it lies.
pub fn undo(now: &KnotGraph, attempt: &[Command], before: &KnotGraph) -> Vec<Candidate> {
    let mut path: Vec<P2> = Vec::new();
    let mut held = None;
    for c in attempt {
        match bind(c, before, held.as_ref()) {
            Ok(Bound::Grasp(r)) => path.push(top(&r.point)),
            Ok(Bound::Move(m)) => path.push(m.destination),
            _ => {}
        }
        if let Ok(b) = bind(c, before, held.as_ref()) {
            held = b.held_after(held);
        }
    }
    let mut out = Vec::new();
    let Some(&laid) = path.last() else {
        return out;
    };
    let Ok((grasp, _, miss)) = crate::motion::synthesize_grasp(now, &laid) else {
        return out;
    };
    if miss > 0.03 {
        return out;
    }
    let back: Vec<P2> = path.iter().rev().skip(1).copied().collect();
    for exc in [0.0, 0.25, -0.25] {
        let mut from = laid;
        let mut way = Vec::new();
        for (k, q) in back.iter().enumerate() {
            let h = heading(&(q - from));
            way.push((*q, h, if k == 0 { exc } else { 0.0 }));
            from = *q;
        }
        if let Some(cmds) = moves_through(now, &grasp, &way) {
            out.push(Candidate {
                commands: cmds,
                choice: format!("carry the rope back the way it came, swing {exc:+.2}"),
                tip_goal: None,
                carry_height: None,
            });
        }
    }
    out
}

/// Candidates for a phase on the observed graph.
pub fn candidates(kind: &PhaseKind, graph: &KnotGraph) -> Vec<Candidate> {
    let mut out = base_candidates(kind, graph);
    out.retain(|c| grasps_clear(graph, c));
    // Crossing moves are also tried carried higher: less of the carried rope then drags over
    // (and jams against) the strand it crosses.
    if matches!(kind, PhaseKind::CrossOver { .. }) {
        let high: Vec<Candidate> = out
            .iter()
            .map(|c| Candidate {
                carry_height: Some(HIGH_CARRY_M),
                choice: format!("{}, carried at {:.0} cm", c.choice, HIGH_CARRY_M * 100.0),
                ..c.clone()
            })
            .collect();
        out.extend(high);
        // A short end carried high lifts most of what lies beyond its crossing off the table
        // and draws it through the crossings behind (seen pulling the figure eight's loop
        // out); carried low, the rope hangs from the hand to the table near its crossing.
        let tail = graph.segments.last().map_or(0.0, |s| s.length());
        if !graph.crossings.is_empty() && tail < SHORT_END_M {
            let low: Vec<Candidate> = out
                .iter()
                .filter(|c| c.carry_height.is_none())
                .map(|c| Candidate {
                    carry_height: Some(LOW_CARRY_M),
                    choice: format!("{}, carried at {:.0} cm", c.choice, LOW_CARRY_M * 100.0),
                    ..c.clone()
                })
                .collect();
            out.extend(low);
        }
    }
    out
}

/// An end shorter than this beyond its last crossing is also tried carried low (m).
pub const SHORT_END_M: f64 = 0.35;

/// How far a grasp keeps from any other strand (m): the open fingers reach 2 cm either side
/// of the rope and the finger is 2.5 cm wide, so a grasp nearer a crossing than this may take
/// the strand lying over it (and drag that instead) or close on both.
pub const GRASP_CLEARANCE_M: f64 = 0.022;

/// Whether a candidate's grasp (its first command, if any) keeps clear of other strands: no
/// point of the rope farther than 4 cm along it from the grasp lies within
/// [`GRASP_CLEARANCE_M`] of the grasped point.
pub fn grasps_clear(graph: &KnotGraph, c: &Candidate) -> bool {
    let Some(first @ Command::Grasp(_)) = c.commands.first() else {
        return true;
    };
    let Ok(Bound::Grasp(g)) = bind(first, graph, None) else {
        return false;
    };
    let at = top(&g.point);
    let pts = graph.centerline.points();
    let cum = graph.centerline.cumulative();
    !pts.iter()
        .zip(cum)
        .any(|(p, s)| (s - g.arc_length).abs() > 0.04 && (top(p) - at).norm() < GRASP_CLEARANCE_M)
}

/// The higher carry height crossing moves are also tried at (m).
pub const HIGH_CARRY_M: f64 = crate::cell::reach::HIGHEST_CARRY_M;

fn base_candidates(kind: &PhaseKind, graph: &KnotGraph) -> Vec<Candidate> {
    match *kind {
        PhaseKind::Prepare => prepare(graph),
        PhaseKind::CrossOver { from, target } => carry_across(graph, from, target),
        PhaseKind::UnderApproach { from, target } => approach(graph, from, target),
        PhaseKind::UnderLift { from, target } => lift(graph, from, target),
        PhaseKind::UnderPull { .. } => pull(graph),
        PhaseKind::Lengthen { fraction, toward } => lengthen(graph, fraction, toward),
        PhaseKind::Extend { amount, curving } => extend(graph, amount, curving),
    }
}

/// How far back from the tip the rope first lies in the working area (m), if it does.
fn reachable_back(graph: &KnotGraph) -> Option<f64> {
    let line = &graph.centerline;
    let total = line.length();
    let mut back = 0.0;
    while back < total {
        if in_reach(&top(&line.at_arc_length(total - back).point)) {
            return Some(back);
        }
        back += 0.01;
    }
    None
}

/// Whether a table point lies in the working area's central box, where preparation lays the
/// free end (what the arm reaches with the most room to spare).
fn in_box(p: &P2) -> bool {
    p.x.abs() <= REACH_X && p.y >= REACH_Y_MIN && p.y <= REACH_Y_MAX
}

fn prepare(graph: &KnotGraph) -> Vec<Candidate> {
    let standing = top(&graph.standing_end());
    let centre = P2::new(0.0, 0.01);
    let inward = heading(&(centre - standing));
    let mut out = Vec::new();
    // Near the tip; or, where the end has drifted out of reach, the first rope in reach.
    let mut backs = vec![0.04, 0.08];
    if let Some(b) = reachable_back(graph).filter(|b| *b > 0.04) {
        backs = vec![b + 0.02, b + 0.06];
    }
    let last_len = graph.segments.last().map_or(0.0, |s| s.length());
    backs.retain(|b| *b < 0.85 * last_len);
    for back in backs {
        let Some(g) = grasp_end(graph, back) else {
            continue;
        };
        for turn in [0.0f64, 0.5, -0.5, 1.0, -1.0] {
            for reach in [0.12, 0.2] {
                let dest = centre + unit(inward + turn) * reach;
                if !in_box(&dest) {
                    continue;
                }
                let h = inward + turn;
                for exc in [0.0, 0.3, -0.3] {
                    if let Some(cmds) = moves_through(graph, &g, &[(dest, h, exc)]) {
                        out.push(Candidate {
                            commands: cmds,
                            choice: format!(
                                "hold {:.0} cm from the tip, lay it {:.0} cm past the middle at {:+.0}°, swing {exc:+.1}",
                                back * 100.0,
                                reach * 100.0,
                                turn.to_degrees()
                            ),
                            tip_goal: Some(dest + unit(h) * back),
                            carry_height: None,
                        });
                    }
                }
            }
        }
    }
    out
}

fn carry_across(graph: &KnotGraph, from: Side, target: usize) -> Vec<Candidate> {
    let mut out = Vec::new();
    let Some(last) = graph.segments.len().checked_sub(1) else {
        return out;
    };
    let same = target == last;
    for p in [0.5, 0.35, 0.65, 0.2, 0.8] {
        let p = if same { p * 0.6 } else { p };
        let Some(c) = on_segment(graph, target, p) else {
            continue;
        };
        let ns = left_of(c.heading) * side_sign(from);
        for back in [0.025, 0.05, 0.09] {
            let Some(g) = grasp_end(graph, back) else {
                continue;
            };
            let Ok(Bound::Grasp(gp)) = bind(&g, graph, None) else {
                continue;
            };
            let held = top(&gp.point);
            let on_from_side = (held - c.point).dot(&ns) > 0.02;
            // Lay the end in the free space past the segment, not across the next strand.
            let free = free_run(
                graph,
                c.point,
                -ns,
                (c.arc - 0.03, c.arc + 0.03),
                gp.arc_length - 0.25,
                0.012,
                0.25,
            );
            // The tip goes `back` beyond the hand, which must be past the segment: straight on
            // where there is room, or turned along the segment (curled into a small loop)
            // where there is not.
            let mut lays: Vec<(f64, f64)> = Vec::new();
            let turns: &[f64] = if free < 0.2 {
                &[0.0, 1.0, -1.0]
            } else {
                &[0.0]
            };
            for &turn in turns {
                for f in [0.3, 0.45, 0.7] {
                    let past = (f * free).min(0.22) - back * turn.cos();
                    if past >= 0.015 && (turn == 0.0 || past + back * turn.cos() < 0.8 * free) {
                        lays.push((past, turn));
                    }
                }
            }
            for (past, turn) in lays {
                let dest = c.point - ns * past;
                let h = heading(&(-ns)) + turn;
                let mut paths: Vec<Vec<(P2, f64, f64)>> = Vec::new();
                if on_from_side {
                    paths.push(vec![(dest, h, 0.0)]);
                    paths.push(vec![(dest, h, 0.2)]);
                    paths.push(vec![(dest, h, -0.2)]);
                }
                for a in [0.08, 0.14] {
                    let start = c.point + ns * a;
                    for exc in [0.0, 0.35, -0.35] {
                        paths.push(vec![(start, h, exc), (dest, h, 0.0)]);
                    }
                }
                for path in paths {
                    let choice = format!(
                        "cross at {p:.2} of segment {target}, hold {:.0} cm from the tip, lay it {:.0} cm past turned {:+.0}°, via {} point(s), swing {:+.2}",
                        back * 100.0,
                        past * 100.0,
                        turn.to_degrees(),
                        path.len(),
                        path[0].2
                    );
                    out.extend(along_path(graph, &g, &path, choice, dest + unit(h) * back));
                }
            }
        }
    }
    out
}

fn approach(graph: &KnotGraph, from: Side, target: usize) -> Vec<Candidate> {
    let mut out = Vec::new();
    // Where the end already lies beside the segment on the `from` side, the best approach
    // may be none: the lift can be made over it as it lies.
    let tip = top(&graph.free_end());
    if let Some(gap) = end_beside(graph, from, target) {
        out.push(Candidate {
            commands: Vec::new(),
            choice: format!(
                "leave the end where it lies, {:.0} cm beside segment {target}",
                gap * 100.0
            ),
            tip_goal: Some(tip),
            carry_height: None,
        });
    }
    let last = graph.segments.len().saturating_sub(1);
    let Some(end_arc) = graph.segments.get(last).map(|s| s.start_arc_length) else {
        return out;
    };
    let same = target == last;
    for p in [0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9] {
        let p = if same { p * 0.6 } else { p };
        let Some(c) = on_segment(graph, target, p) else {
            continue;
        };
        let ns = left_of(c.heading) * side_sign(from);
        let h = heading(&(-ns));
        // Room on the `from` side for the end and the hand behind it.
        let moving = if same {
            graph.centerline.length() - 0.25
        } else {
            end_arc
        };
        let room = free_run(
            graph,
            c.point,
            ns,
            (c.arc - 0.03, c.arc + 0.03),
            moving,
            0.012,
            0.3,
        );
        for back in [0.02, 0.03, 0.05, 0.08] {
            let Some(g) = grasp_end(graph, back) else {
                continue;
            };
            for gap in [0.025, 0.04] {
                if gap + back > room {
                    continue;
                }
                // The tip `gap` from the segment: the hand `back` behind it.
                let dest = c.point + ns * (gap + back);
                for path in [
                    vec![(dest, h, 0.0)],
                    vec![(c.point + ns * (gap + back + 0.08), h, 0.3), (dest, h, 0.0)],
                    vec![
                        (c.point + ns * (gap + back + 0.08), h, -0.3),
                        (dest, h, 0.0),
                    ],
                ] {
                    let choice = format!(
                        "lay the tip {:.0} cm beside {p:.2} of segment {target}, held {:.0} cm back, {} move(s)",
                        gap * 100.0,
                        back * 100.0,
                        path.len()
                    );
                    out.extend(along_path(graph, &g, &path, choice, c.point + ns * gap));
                }
            }
        }
    }
    out
}

/// How far the free end lies beside segment `target` on its `from` side (m), where it lies
/// there for a lift to be made over it: its nearest point of the segment within 15 cm, and
/// on that side by 0.5–12 cm. What an approach must leave (and is checked for after it ran:
/// the code cannot tell it).
pub fn end_beside(graph: &KnotGraph, from: Side, target: usize) -> Option<f64> {
    let tip = top(&graph.free_end());
    let c = on_segment(graph, target, nearest_proportion(graph, target, &tip)?)?;
    let gap = (tip - c.point).dot(&(left_of(c.heading) * side_sign(from)));
    ((0.005..0.12).contains(&gap) && (tip - c.point).norm() < 0.15).then_some(gap)
}

/// The point of segment `target` nearest `q`, as a proportion. Where the segment is the last
/// one (the end crosses its own rope), only the part of it a quarter metre or more short of
/// the tip counts: the rest is the end itself.
pub fn nearest_proportion(graph: &KnotGraph, target: usize, q: &P2) -> Option<f64> {
    let seg = graph.segments.get(target)?;
    let pts = seg.contour.points();
    let cum = seg.contour.cumulative();
    let len = seg.length().max(1e-9);
    let limit = if target + 1 == graph.segments.len() {
        (len - 0.25).max(0.3 * len)
    } else {
        len
    };
    let (i, _) = pts
        .iter()
        .enumerate()
        .filter(|(i, _)| cum[*i] <= limit)
        .map(|(i, p)| (i, (top(p) - q).norm()))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    Some((cum[i] / len).clamp(0.1, 0.9))
}

fn lift(graph: &KnotGraph, from: Side, target: usize) -> Vec<Candidate> {
    let mut out = Vec::new();
    let tip = top(&graph.free_end());
    let Some(p0) = nearest_proportion(graph, target, &tip) else {
        return out;
    };
    let len = graph
        .segments
        .get(target)
        .map_or(0.0, |s| s.length())
        .max(1e-3);
    for dp_m in [0.0, -0.04, 0.04, -0.08, 0.08] {
        let p = (p0 + dp_m / len).clamp(0.05, 0.95);
        let Some(c) = on_segment(graph, target, p) else {
            continue;
        };
        let ns = left_of(c.heading) * side_sign(from);
        let along = unit(c.heading);
        let tip_gap = (tip - c.point).dot(&ns).max(0.0);
        let grasp = Command::Grasp(SegmentPosition {
            segment: target,
            proportion: (p * 1000.0).round() / 1000.0,
        });
        for over in [0.03, 0.05, 0.08] {
            for shift in [0.0, 0.04, -0.04] {
                let dest = c.point + ns * (tip_gap + over) + along * shift;
                if !in_view(&dest) {
                    continue;
                }
                let Some(cmds) = moves_through(graph, &grasp, &[(dest, c.heading, 0.0)]) else {
                    continue;
                };
                // Carried low, little of the segment hangs from the hand to be laid down in a
                // heap; carried high, little of it drags over the end.
                for height in [LOW_CARRY_M, 0.10, HIGH_CARRY_M] {
                    out.push(Candidate {
                        commands: cmds.clone(),
                        choice: format!(
                            "lift segment {target} at {p:.2} and lay it {:.0} cm past the tip, {:+.0} cm along, carried at {:.0} cm",
                            over * 100.0,
                            shift * 100.0,
                            height * 100.0
                        ),
                        tip_goal: None,
                        carry_height: Some(height),
                    });
                }
            }
        }
    }
    out
}

/// The lowest carry height a lift is tried at (m).
pub const LOW_CARRY_M: f64 = 0.05;

/// Pulls the end on along its own heading: after the approach it points across the lifted
/// segment, so straight on is out through the mouth of the lifted bight.
fn pull(graph: &KnotGraph) -> Vec<Candidate> {
    let mut out = Vec::new();
    let tip = top(&graph.free_end());
    let last = graph.segments.len().saturating_sub(1);
    let Some(g_tip) = on_segment(graph, last, 1.0) else {
        return out;
    };
    let h = g_tip.heading;
    // Held as near the tip as the fingers allow, too: an end just past the strand it passed
    // under has no other grasp clear of that strand.
    for back in [0.012, 0.02, 0.035] {
        let Some(g) = grasp_end(graph, back) else {
            continue;
        };
        for on in [0.06, 0.09] {
            for turn in [0.0f64, 0.3, -0.3] {
                let dest = tip + unit(h + turn) * on - unit(h + turn) * back;
                if !in_view(&dest) {
                    continue;
                }
                if let Some(cmds) = moves_through(graph, &g, &[(dest, h + turn, 0.0)]) {
                    out.push(Candidate {
                        commands: cmds,
                        choice: format!(
                            "pull the end {:.0} cm on at {:+.0}°, held {:.1} cm back",
                            on * 100.0,
                            turn.to_degrees(),
                            back * 100.0
                        ),
                        tip_goal: Some(tip + unit(h + turn) * on),
                        carry_height: None,
                    });
                }
            }
        }
    }
    out
}

fn extend(graph: &KnotGraph, amount: Amount, curving: Option<Curve>) -> Vec<Candidate> {
    let mut out = Vec::new();
    let last = graph.segments.len().saturating_sub(1);
    let Some(t) = on_segment(graph, last, 1.0) else {
        return out;
    };
    let dist = match amount {
        Amount::ALittle => 0.05,
        Amount::Normal => 0.10,
        Amount::ALot => 0.18,
    };
    let bend = match curving {
        None => 0.0,
        Some(c) => {
            let a = match c.sharpness {
                Sharpness::Widely => 45f64,
                Sharpness::Normally => 90.0,
                Sharpness::Sharply => 135.0,
            }
            .to_radians();
            a * side_sign(c.side)
        }
    };
    for back in [0.04, 0.07] {
        let Some(g) = grasp_end(graph, back) else {
            continue;
        };
        for scale in [1.0, 0.7] {
            let h = t.heading + bend;
            let dest = t.point + unit(t.heading + bend * 0.5) * dist * scale - unit(h) * back;
            if !in_view(&dest) {
                continue;
            }
            if let Some(cmds) = moves_through(graph, &g, &[(dest, h, 0.15 * bend.signum())]) {
                out.push(Candidate {
                    commands: cmds,
                    choice: format!(
                        "extend {:.0} cm, turning {:+.0}°",
                        dist * scale * 100.0,
                        bend.to_degrees()
                    ),
                    tip_goal: Some(dest + unit(h) * back),
                    carry_height: None,
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::P3;

    fn straight() -> KnotGraph {
        let pts: Vec<P3> = (0..=100)
            .map(|i| P3::new(-0.3 + 0.006 * i as f64, -0.05, 0.003))
            .collect();
        KnotGraph::from_centerline(&pts).unwrap()
    }

    /// A rope along +x that turns back on a 1.5 cm bend and runs back 3 cm to its left.
    fn hooked() -> KnotGraph {
        let mut pts: Vec<P3> = (0..=100)
            .map(|i| P3::new(-0.4 + 0.005 * i as f64, 0.0, 0.003))
            .collect();
        pts.extend((1..20).map(|k| {
            let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 20.0;
            P3::new(0.1 + 0.015 * a.cos(), 0.015 + 0.015 * a.sin(), 0.003)
        }));
        pts.extend((0..=60).map(|i| P3::new(0.1 - 0.005 * i as f64, 0.03, 0.003)));
        KnotGraph::from_centerline(&pts).unwrap()
    }

    #[test]
    fn an_end_lying_beside_a_segment_is_told_by_its_side() {
        let g = hooked();
        assert!(g.crossings.is_empty(), "{}", g.gauss_code());
        let gap = end_beside(&g, Side::Left, 0).expect("the end lies on the left");
        assert!((gap - 0.03).abs() < 0.005, "{gap}");
        assert_eq!(end_beside(&g, Side::Right, 0), None);
        assert_eq!(end_beside(&straight(), Side::Left, 0), None);
    }

    #[test]
    fn every_candidate_binds_to_the_rope_and_ends_with_a_drop() {
        let g = straight();
        for kind in [
            PhaseKind::Prepare,
            PhaseKind::CrossOver {
                from: Side::Left,
                target: 0,
            },
            PhaseKind::UnderApproach {
                from: Side::Right,
                target: 0,
            },
            PhaseKind::Extend {
                amount: Amount::ALittle,
                curving: None,
            },
        ] {
            let cands = candidates(&kind, &g);
            assert!(cands.len() >= 3, "{kind:?}: {}", cands.len());
            for c in &cands {
                if c.commands.is_empty() {
                    continue;
                }
                assert!(matches!(c.commands[0], Command::Grasp(_)), "{c:?}");
                assert_eq!(c.commands.last(), Some(&Command::Drop));
                let prog = crate::lang::parametric::Program {
                    statements: c
                        .commands
                        .iter()
                        .map(|c| crate::lang::parametric::Statement {
                            command: *c,
                            line: 1,
                        })
                        .collect(),
                    warnings: vec![],
                };
                crate::motion::bind_program(&prog, &g).unwrap();
            }
        }
    }

    #[test]
    fn a_cross_over_from_left_lays_the_end_on_the_right_of_the_crossed_segment() {
        // The rope runs along +x: its left is +y. From left, the end must end at y < -0.05.
        let g = straight();
        let cands = candidates(
            &PhaseKind::CrossOver {
                from: Side::Left,
                target: 0,
            },
            &g,
        );
        for c in &cands {
            let goal = c.tip_goal.unwrap();
            assert!(goal.y < -0.1, "{} ends at {goal:?}", c.choice);
        }
    }

    #[test]
    fn no_grasp_is_proposed_within_a_fingers_reach_of_another_strand() {
        // Two parallel strands 1.5 cm apart (a hairpin): a grasp on either would close on both.
        let pts: Vec<P3> = (0..=100)
            .map(|i| P3::new(-0.3 + 0.006 * i as f64, -0.05, 0.003))
            .chain((0..=100).map(|i| {
                let a = std::f64::consts::PI * i as f64 / 100.0;
                P3::new(0.3 + 0.0075 * a.sin(), -0.0425 - 0.0075 * a.cos(), 0.003)
            }))
            .chain((0..=30).map(|i| P3::new(0.3 - 0.006 * i as f64, -0.035, 0.003)))
            .collect();
        let g = KnotGraph::from_centerline(&pts).unwrap();
        assert!(g.crossings.is_empty(), "{}", g.gauss_code());
        let near_tip = Candidate {
            commands: vec![grasp_end(&g, 0.03).unwrap(), Command::Drop],
            choice: String::new(),
            tip_goal: None,
            carry_height: None,
        };
        assert!(!grasps_clear(&g, &near_tip));
        let far_away = Candidate {
            commands: vec![
                Command::Grasp(SegmentPosition {
                    segment: 0,
                    proportion: 0.2,
                }),
                Command::Drop,
            ],
            ..near_tip.clone()
        };
        assert!(grasps_clear(&g, &far_away));
        // And none the planner proposes breaks the rule.
        for c in candidates(&PhaseKind::Prepare, &g) {
            assert!(grasps_clear(&g, &c), "{}", c.choice);
        }
    }
}
