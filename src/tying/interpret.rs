//! Interpretive execution of a segment-level program (paper §6, and the error detection §7
//! proposes): statement by statement, look, check that the rope is as the statements so far
//! intend, realise the next phase by predicting candidates on the belief rope, run the best,
//! look again and compare the signed Gauss code with the intended one; recover when it differs.

use super::belief::{CellDescription, belief_world};
use super::predict::{PlannerModel, Prediction, plannable, predict, tip};
use super::realise::{Candidate, PhaseKind, candidates, cross_phases, end_beside, in_reach};
use crate::cell::{ArmWorkcell, CellError, Workcell};
use crate::geometry::top;
use crate::knot::KnotGraph;
use crate::lang::parametric::Command;
use crate::lang::segment_compile::{Compiled, IntentAction};
use crate::motion::plan::ArmState;
use serde::Serialize;

/// Bounds and switches of a run.
#[derive(Clone, Debug)]
pub struct TieOptions {
    /// Draw the free end into the working area before the first statement.
    pub prepare: bool,
    /// Tries of one phase before the statement is given up.
    pub tries_per_phase: usize,
    /// Restarts of a statement (after its crossing came undone) before giving up.
    pub restarts_per_statement: usize,
    /// Recoveries (retries and restarts) in the whole program.
    pub recoveries_per_program: usize,
    /// Threads predicting candidates (default: every core).
    pub threads: usize,
}

impl Default for TieOptions {
    fn default() -> Self {
        TieOptions {
            prepare: true,
            tries_per_phase: 3,
            restarts_per_statement: 1,
            recoveries_per_program: 8,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }
}

/// What went wrong, as the comparison of intended and observed codes tells it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum TieFailure {
    /// No candidate was predicted to do the phase (or none could be planned).
    NoRealisation { why: String },
    /// The rope looks as before: the crossing was not made.
    CrossingNotMade,
    /// As many crossings as intended, but not the intended code (wrong way, layer or place).
    MadeOtherWay,
    /// More crossings than intended.
    ExtraCrossing,
    /// Fewer crossings than before the statement: an earlier crossing was pulled out.
    CrossingPulledOut,
    /// Vision could not trace the image, or disagreed with itself on a second look.
    VisionUnsure { why: String },
    /// The arm or the line refused (reach, limits, the workspace, a controller error).
    Cell { why: String },
    /// A cross under's approach ran, but the end does not lie beside the segment to be
    /// lifted over it (the code cannot tell: it is the same before and after).
    EndNotPlaced { segment: usize },
}

impl TieFailure {
    /// A short name for tallies.
    pub fn kind(&self) -> &'static str {
        match self {
            TieFailure::NoRealisation { .. } => "no realisation predicted to work",
            TieFailure::CrossingNotMade => "crossing not made",
            TieFailure::MadeOtherWay => "crossing made the wrong way or place",
            TieFailure::ExtraCrossing => "an extra crossing",
            TieFailure::CrossingPulledOut => "an earlier crossing pulled out",
            TieFailure::VisionUnsure { .. } => "vision unsure",
            TieFailure::Cell { .. } => "arm or line refused",
            TieFailure::EndNotPlaced { .. } => "end not laid beside the segment",
        }
    }

    /// Classifies an observed code against the codes before and intended after a phase.
    pub fn classify(before: &str, intended: &str, observed: &str) -> TieFailure {
        let count = |c: &str| c.split_whitespace().count();
        if observed == before {
            TieFailure::CrossingNotMade
        } else if count(observed) < count(before) {
            TieFailure::CrossingPulledOut
        } else if count(observed) > count(intended) {
            TieFailure::ExtraCrossing
        } else {
            TieFailure::MadeOtherWay
        }
    }
}

impl std::fmt::Display for TieFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TieFailure::NoRealisation { why } => {
                write!(f, "no realisation predicted to work: {why}")
            }
            TieFailure::VisionUnsure { why } => write!(f, "vision unsure: {why}"),
            TieFailure::Cell { why } => write!(f, "the arm or line refused: {why}"),
            TieFailure::EndNotPlaced { segment } => write!(
                f,
                "the end was not laid beside segment {segment}, on the side it is to pass under from"
            ),
            other => f.write_str(other.kind()),
        }
    }
}

/// One executed attempt at a phase.
#[derive(Clone, Debug, Serialize)]
pub struct Attempt {
    pub phase: String,
    pub choice: String,
    pub commands: Vec<String>,
    pub candidates: usize,
    pub predicted_ok: usize,
    pub predicted_code: Option<String>,
    pub observed_code: Option<String>,
    pub outcome: String,
}

/// One statement's record.
#[derive(Clone, Debug, Serialize)]
pub struct StatementReport {
    /// 0 for the preparation, then the statement's source line.
    pub line: usize,
    pub text: String,
    pub intended_code: String,
    pub observed_code: Option<String>,
    pub attempts: Vec<Attempt>,
    pub recoveries: usize,
}

/// How a run went.
#[derive(Clone, Debug, Serialize)]
pub struct TieOutcome {
    pub statements: Vec<StatementReport>,
    /// The failure that ended the run, with the source line of its statement (0: preparation).
    pub failure: Option<(usize, TieFailure)>,
    /// The code vision saw at the end (None when the run stopped on an error).
    pub final_code: Option<String>,
    pub intended_code: String,
}

impl TieOutcome {
    /// Whether the run ran to the end and saw the intended code.
    pub fn seen_tied(&self) -> bool {
        self.failure.is_none() && self.final_code.as_deref() == Some(self.intended_code.as_str())
    }
}

/// A progress event, for printing and session records.
pub enum TieEvent<'a> {
    /// A look at the rope.
    Look {
        line: usize,
        result: &'a Result<crate::cell::Executed, CellError>,
    },
    /// A parametric command run for statement `line`.
    Command {
        line: usize,
        command: &'a Command,
        result: &'a Result<crate::cell::Executed, CellError>,
    },
    /// An attempt finished.
    Attempt { line: usize, attempt: &'a Attempt },
}

/// The model the planner predicts with, from the cell's set-up (never its rope).
pub fn planner_model(cell: &ArmWorkcell, description: CellDescription) -> PlannerModel {
    PlannerModel {
        arm: cell.arm_model().clone(),
        settings: *cell.plan_settings(),
        cell: description,
    }
}

pub(super) struct Scored {
    pub candidate: Candidate,
    pub prediction: Option<Prediction>,
    /// Why the candidate could not be planned, when it could not.
    pub unplannable: Option<String>,
    pub score: Option<f64>,
    /// Why a predicted candidate will not do, when it will not.
    pub rejected: Option<&'static str>,
    /// How many of the sampled candidates of the phase after were predicted to work on this
    /// one's outcome (and how many were sampled), where that was looked at.
    pub ahead: Option<(usize, usize)>,
}

/// A cross under's end lying at least this far past its new crossing needs no pull (m): a
/// shorter end cannot be taken again clear of the strand it just passed under (a 6 cm end,
/// seen after the figure eight's second statement, left no grasp for drawing it on).
const PULL_UNLESS_M: f64 = 0.08;

/// The end is drawn on only where the rope beyond its crossing is short of this part of what
/// the statements still to come need.
const LENGTHEN_UNLESS: f64 = 0.8;

/// Whether an optional phase can be skipped on the rope as it lies: a pull where the end
/// already lies well past its new crossing, a lengthening where the rope beyond the crossing
/// is near enough what is still needed.
pub(super) fn phase_not_needed(kind: &PhaseKind, observed: &KnotGraph, target: &str) -> bool {
    match kind {
        PhaseKind::UnderPull { .. } => {
            observed.gauss_code() == target
                && observed
                    .segments
                    .last()
                    .is_some_and(|s| s.length() >= PULL_UNLESS_M)
        }
        PhaseKind::Lengthen { fraction, .. } => {
            let (tail, need) = super::realise::tail_and_need(observed, *fraction);
            tail >= LENGTHEN_UNLESS * need
        }
        _ => false,
    }
}

/// The model with a candidate's carry height.
fn with_carry(model: &PlannerModel, c: &Candidate) -> PlannerModel {
    let mut m = model.clone();
    if let Some(h) = c.carry_height {
        m.settings.carry_height = h;
    }
    m
}

/// Runs a candidate's commands on the cell, at its carry height; reports each command.
fn execute_candidate(
    cell: &mut ArmWorkcell,
    c: &Candidate,
    line: usize,
    report: &mut impl FnMut(TieEvent<'_>),
) -> Result<(), CellError> {
    let default = cell.plan_settings().carry_height;
    if let Some(h) = c.carry_height {
        cell.plan_settings_mut().carry_height = h;
    }
    let cmds = &c.commands;
    let mut result = Ok(());
    for (k, cmd) in cmds.iter().enumerate() {
        let r = cell.execute_with(cmd, cmds.get(k + 1));
        report(TieEvent::Command {
            line,
            command: cmd,
            result: &r,
        });
        if let Err(e) = r {
            result = Err(e);
            break;
        }
    }
    cell.plan_settings_mut().carry_height = default;
    result
}

/// The code a phase starts from and the code it is meant to give.
pub(super) fn phase_codes<'a>(
    kind: &PhaseKind,
    before: &'a str,
    after: &'a str,
) -> (&'a str, &'a str) {
    match kind {
        PhaseKind::Prepare | PhaseKind::UnderApproach { .. } | PhaseKind::Extend { .. } => {
            (before, before)
        }
        PhaseKind::CrossOver { .. } | PhaseKind::UnderLift { .. } => (before, after),
        PhaseKind::UnderPull { .. } | PhaseKind::Lengthen { .. } => (after, after),
    }
}

/// What the statements still to come need of the rope a phase leaves (pass 1 knows).
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Needs {
    /// The part of the rope they need beyond the end's last crossing.
    pub tail: f64,
    /// The segment the next statement crosses, numbered as in this statement's result.
    pub next_target: Option<usize>,
    /// The next statement's first phase: what the rope this statement leaves must let the arm
    /// do next.
    pub next_phase: Option<PhaseKind>,
    /// The code the next statement's first phase should give.
    pub next_code: Option<String>,
    /// The code this statement should give (what a cross under's lift is judged by, when its
    /// approach is ranked).
    pub after: String,
}

/// How much of segment `seg` the arm can work at (m): the length of it lying in reach and at
/// least 4 cm from every crossing.
fn workable_length(g: &KnotGraph, seg: usize) -> f64 {
    let Some(s) = g.segments.get(seg) else {
        return 0.0;
    };
    let pts = s.contour.points();
    let cum = s.contour.cumulative();
    let ok = |p: &crate::geometry::P3| {
        let q = top(p);
        in_reach(&q) && g.crossings.iter().all(|c| (c.at - q).norm() >= 0.04)
    };
    (1..pts.len())
        .filter(|&i| ok(&pts[i]) && ok(&pts[i - 1]))
        .map(|i| cum[i] - cum[i - 1])
        .sum()
}

/// How good a predicted outcome is; why it will not do where it will not (not the phase's
/// intended code, off the table, …).
fn score(
    kind: &PhaseKind,
    target: &str,
    needs: &Needs,
    observed: &KnotGraph,
    c: &Candidate,
    p: &Prediction,
) -> Result<f64, &'static str> {
    let g = p.graph.as_ref().ok_or("degenerate rope")?;
    if g.gauss_code() != target {
        return Err("not the intended code");
    }
    if let Some(why) = leaves_view(g) {
        return Err(why);
    }
    // An approach is done only with the end beside the segment, as it is judged when run.
    if let PhaseKind::UnderApproach {
        from,
        target: segment,
    } = *kind
        && end_beside(g, from, segment).is_none()
    {
        return Err("end not beside the segment");
    }
    let t = tip(g);
    let mut s = 1.0;
    // The hand let go (pulled taut, or jammed rope into rope): the outcome then rests on
    // where it happened to let go.
    if p.world.stats.slips > 0 {
        s -= 0.6;
    }
    // Rope pressed into rope near the point where the simulated hand lets go is a risk.
    let d = p.world.diameter();
    s -= 20.0 * (p.world.stats.max_penetration / d - 0.02).max(0.0);
    if !in_reach(&t) {
        s -= 0.5;
    }
    if let Some(goal) = c.tip_goal {
        let miss = (t - goal).norm();
        // An end laid beside a segment should lie there: the lift is made over it (but the
        // lift is planned on where it does lie, so a near miss may still serve).
        let weight = if matches!(kind, PhaseKind::UnderApproach { .. }) {
            6.0
        } else {
            3.0
        };
        s -= weight * (miss - 0.02).max(0.0);
    }
    // The crossing the lift will make there closes a loop of all the rope from it to the end:
    // the nearer the free end along the rope it is made, the less rope that loop takes from
    // the statements still to come (seen making the figure eight's lower lobe 36 cm of a
    // 1 m rope, and leaving 11 cm for its last two statements).
    if let PhaseKind::UnderApproach {
        target: segment, ..
    } = *kind
        && let Some(enclosed) = rope_to_come_beyond(g, segment)
    {
        s -= ENCLOSED_WEIGHT * enclosed;
    }
    // An end laid beside a segment to be lifted over it is better well away from crossings:
    // lifting the segment there drags the crossing with it.
    if matches!(kind, PhaseKind::UnderApproach { .. }) {
        let near = g
            .crossings
            .iter()
            .map(|c| (c.at - t).norm())
            .fold(0.08f64, f64::min);
        s += 5.0 * near;
    }
    // Rope left beyond the last crossing for what is still to come (pass 1 knows how much).
    if !g.crossings.is_empty() {
        let last = g.segments.last().map_or(0.0, |s| s.length());
        let needed = needs.tail * g.centerline.length();
        s -= 3.0 * (needed - last).max(0.0);
        s += 0.5 * last.min(0.15);
    }
    // A segment to be lifted over the end needs slack: a taut one (a straight standing part
    // from the clamp to a crossing) drags the crossing, or slips from the hand.
    if let Some(PhaseKind::UnderApproach { target, .. } | PhaseKind::UnderLift { target, .. }) =
        follow_phase(kind, needs)
    {
        let sl = slack(g, target);
        s += 6.0 * sl.min(0.06);
        if sl < 0.02 {
            s -= 0.5;
        }
    }
    // The segment the next statement crosses must lie where the arm can work at it, away
    // from crossings: a loop made near the clamp leaves the standing part at the edge.
    if let Some(next) = needs.next_target
        && !matches!(kind, PhaseKind::UnderApproach { .. })
    {
        let room = workable_length(g, next);
        s += 3.0 * room.min(0.12);
        if room < 0.06 {
            s -= 1.0;
        }
    }
    // Crossings apart from each other, and the free end apart from the strands it did not cross.
    let sep = g
        .crossings
        .iter()
        .enumerate()
        .flat_map(|(i, a)| {
            g.crossings[i + 1..]
                .iter()
                .map(move |b| (a.at - b.at).norm())
        })
        .fold(0.06f64, f64::min);
    s += 4.0 * sep;
    // Disturb what is already tied as little as possible.
    let n = observed.centerline.len().min(g.centerline.len());
    let preparing = matches!(kind, PhaseKind::Prepare);
    if n > 2 && !preparing {
        let keep = observed
            .segments
            .iter()
            .rev()
            .nth(1)
            .map_or(0.0, |s| s.start_arc_length + s.length());
        let mut moved = 0.0;
        let mut k = 0;
        for (a, pt) in observed
            .centerline
            .points()
            .iter()
            .zip(observed.centerline.cumulative())
        {
            if *pt > keep {
                break;
            }
            if let Some((q, _)) = g.centerline.nearest_top(&top(a)) {
                moved += (top(&q.point) - top(a)).norm();
                k += 1;
            }
        }
        if k > 0 {
            s -= 2.0 * moved / k as f64;
        }
    }
    // Drawing the end on takes rope out of the loops behind it: none may be pulled smaller
    // than later statements need to pass the end through (a small loop also flips out).
    if matches!(
        kind,
        PhaseKind::Lengthen { .. } | PhaseKind::UnderPull { .. }
    ) && smallest_loop(g) < MIN_LOOP_M.min(smallest_loop(observed)) - 0.01
    {
        return Err("a loop pulled too small");
    }
    // Loops kept open, so later statements can pass the end through them: each crossing's
    // loop (the rope between its two passages) scored by its roundness, 4πA/P².
    let roundness = loop_roundness(g);
    s += 0.6 * (roundness / 0.4).min(1.0);
    if preparing {
        // Prefer the rope drawn out (its end far from where it enters) and lying where the
        // arm works.
        let reach = (t - top(&g.standing_end())).norm();
        s += 0.5 * reach.min(0.6);
        let pts = g.centerline.points();
        let inside = pts.iter().filter(|p| in_reach(&top(p))).count();
        s += inside as f64 / pts.len().max(1) as f64;
    }
    Ok(s)
}

/// Whether the predicted rope lies on the table in the camera's view (but for the few
/// centimetres by the clamp, which runs off the table there): a rope carried off the table's
/// edge falls off it, and one out of view cannot be seen or worked.
#[cfg(test)]
fn stays_in_view(g: &KnotGraph) -> bool {
    leaves_view(g).is_none()
}

/// How the predicted rope leaves the table or the view, if it does (see [`stays_in_view`]).
fn leaves_view(g: &KnotGraph) -> Option<&'static str> {
    for (p, _) in g
        .centerline
        .points()
        .iter()
        .zip(g.centerline.cumulative())
        .filter(|(_, s)| **s > 0.08)
    {
        if p.z <= -0.005 {
            return Some("rope below the table top (off its edge)");
        }
        if p.x.abs() > 0.43 || p.y.abs() > 0.32 {
            return Some("rope out of view");
        }
    }
    None
}

/// The rope from the point of `segment` nearest the free end's tip to the free end (m): what a
/// crossing made there will take into its loop, with the tail beyond it.
fn rope_to_come_beyond(g: &KnotGraph, segment: usize) -> Option<f64> {
    let seg = g.segments.get(segment)?;
    let p = super::realise::nearest_proportion(g, segment, &tip(g))?;
    Some(g.centerline.length() - (seg.start_arc_length + p * seg.length()))
}

/// What each metre of rope a cross under's coming crossing will enclose costs an approach.
const ENCLOSED_WEIGHT: f64 = 3.0;

/// The smallest a loop is let be pulled by drawing the end on (m of rope round it).
const MIN_LOOP_M: f64 = 0.2;

/// The rope round the smallest loop (between a crossing's two passages), m; infinite with no
/// crossing.
fn smallest_loop(g: &KnotGraph) -> f64 {
    g.crossings
        .iter()
        .map(|c| (c.over_arc_length - c.under_arc_length).abs())
        .fold(f64::INFINITY, f64::min)
}

/// The least round of the rope's loops (4πA/P² of the rope between a crossing's two passages,
/// closed at the crossing; 1 for a circle, near 0 for a loop pulled flat); 1 with no crossing.
fn loop_roundness(g: &KnotGraph) -> f64 {
    let line = &g.centerline;
    g.crossings
        .iter()
        .map(|c| {
            let (a, b) = (
                c.over_arc_length.min(c.under_arc_length),
                c.over_arc_length.max(c.under_arc_length),
            );
            let pts: Vec<_> = line.slice(a, b).points().iter().map(top).collect();
            if pts.len() < 3 {
                return 0.0;
            }
            let mut area = 0.0;
            let mut perimeter = 0.0;
            for i in 0..pts.len() {
                let (p, q) = (pts[i], pts[(i + 1) % pts.len()]);
                area += p.x * q.y - q.x * p.y;
                perimeter += (q - p).norm();
            }
            let area = area.abs() / 2.0;
            4.0 * std::f64::consts::PI * area / (perimeter * perimeter).max(1e-12)
        })
        .fold(1.0, f64::min)
}

/// Predicts every candidate (in parallel) and sorts them best first.
#[allow(clippy::too_many_arguments)]
pub(super) fn rank(
    model: &PlannerModel,
    kind: &PhaseKind,
    target: &str,
    needs: &Needs,
    observed: &KnotGraph,
    state: &ArmState,
    threads: usize,
) -> Result<Vec<Scored>, String> {
    rank_these(
        model,
        kind,
        target,
        needs,
        observed,
        state,
        threads,
        candidates(kind, observed),
    )
}

/// The phase that works on the rope this one leaves (the lift after an approach; otherwise
/// the next statement's first).
fn follow_phase(kind: &PhaseKind, needs: &Needs) -> Option<PhaseKind> {
    match *kind {
        PhaseKind::UnderApproach { from, target } => Some(PhaseKind::UnderLift { from, target }),
        _ => needs.next_phase,
    }
}

/// How much longer segment `seg` is than the straight line between its ends (m): the slack a
/// lift needs to carry it across the end without pulling the crossing at its far end along.
fn slack(g: &KnotGraph, seg: usize) -> f64 {
    let Some(s) = g.segments.get(seg) else {
        return 0.0;
    };
    let pts = s.contour.points();
    match (pts.first(), pts.last()) {
        (Some(a), Some(b)) => (s.length() - (top(b) - top(a)).norm()).max(0.0),
        _ => 0.0,
    }
}

/// How many of the best candidates are checked for what they leave the next phase.
const NEXT_CHECKED: usize = 8;

/// How many of the next phase's candidates the arm could plan on the rope a scored
/// candidate is predicted to leave, counting up to `enough`.
fn next_phase_options(model: &PlannerModel, s: &Scored, next: &PhaseKind, enough: usize) -> usize {
    let Some(p) = &s.prediction else { return 0 };
    let Some(g) = &p.graph else { return 0 };
    let mut n = 0;
    for c in candidates(next, g) {
        if c.commands.is_empty() || plannable(&with_carry(model, &c), g, &p.state, &c.commands) {
            n += 1;
            if n >= enough {
                break;
            }
        }
    }
    n
}

/// Belief ropes the best candidates are checked on besides the nominal one: the planner does
/// not know today's friction and stiffness, so a realisation that works only for the preset's
/// is less likely to work on the rope.
const ROBUST_VARIANTS: [(f64, f64); 2] = [(0.75, 2.0), (1.3, 0.5)];
/// How many of the best candidates are checked on the variants.
const ROBUST_CHECKED: usize = 6;

#[allow(clippy::too_many_arguments)]
fn rank_these(
    model: &PlannerModel,
    kind: &PhaseKind,
    target: &str,
    needs: &Needs,
    observed: &KnotGraph,
    state: &ArmState,
    threads: usize,
    cands: Vec<Candidate>,
) -> Result<Vec<Scored>, String> {
    let belief = belief_world(observed, &model.cell).map_err(|e| e.to_string())?;
    if cands.is_empty() {
        return Err(format!(
            "no candidate for `{}` on this rope",
            kind.describe()
        ));
    }
    let mut scored: Vec<Scored> = par_map(&cands, threads, |c| {
        let r = predict(&with_carry(model, c), &belief, observed, state, &c.commands);
        let (p, unplannable) = match r {
            Ok(p) => (Some(p), None),
            Err(e) => (None, Some(e.to_string())),
        };
        let judged = p
            .as_ref()
            .map(|p| score(kind, target, needs, observed, c, p));
        Scored {
            candidate: c.clone(),
            prediction: p,
            unplannable,
            score: judged.and_then(|j| j.ok()),
            rejected: judged.and_then(|j| j.err()),
            ahead: None,
        }
    });
    sort_best_first(&mut scored);
    // The best few must leave a rope the next phase can be planned on (within reach and the
    // wrist's range): a crossing made where the arm cannot work at it next is a dead end.
    if let Some(next) = follow_phase(kind, needs) {
        let top: Vec<usize> = (0..scored.len().min(NEXT_CHECKED))
            .filter(|&i| scored[i].score.is_some())
            .collect();
        let counts: Vec<(usize, usize)> = std::thread::scope(|sc| {
            let handles: Vec<_> = top
                .iter()
                .map(|&i| {
                    let s = &scored[i];
                    sc.spawn(move || (i, next_phase_options(model, s, &next, 4)))
                })
                .collect();
            handles.into_iter().filter_map(|h| h.join().ok()).collect()
        });
        for (i, n) in counts {
            if let Some(s) = scored[i].score.as_mut() {
                *s -= match n {
                    0 => 2.0,
                    1..=3 => 0.5,
                    _ => 0.0,
                };
            }
        }
        // The whole list: one that leaves nothing plannable sinks below ones not checked.
        sort_best_first(&mut scored);
    }
    look_ahead(model, kind, needs, &mut scored, threads);
    // The best few, predicted again on ropes grippier and stiffer, or slipperier and softer,
    // than the preset: each variant that fails costs a candidate more than any margin.
    let checked = scored
        .iter()
        .take(ROBUST_CHECKED)
        .filter(|s| s.score.is_some())
        .count();
    if checked > 1 {
        let variants: Vec<_> = ROBUST_VARIANTS
            .iter()
            .filter_map(|(mu, ei)| {
                let mut m = model.clone();
                m.cell.rope.friction_table *= mu;
                m.cell.rope.friction_self *= mu;
                m.cell.rope.bending_stiffness *= ei;
                belief_world(observed, &m.cell).ok().map(|b| (m, b))
            })
            .collect();
        let jobs: Vec<(usize, usize)> = (0..checked)
            .flat_map(|i| (0..variants.len()).map(move |v| (i, v)))
            .collect();
        let fails: Vec<(usize, bool)> = par_map(&jobs, threads, |&(i, v)| {
            let (m, b) = &variants[v];
            let c = &scored[i].candidate;
            let ok = predict(&with_carry(m, c), b, observed, state, &c.commands)
                .ok()
                .and_then(|p| score(kind, target, needs, observed, c, &p).ok())
                .is_some();
            (i, !ok)
        });
        for (i, failed) in fails {
            if failed && let Some(s) = scored[i].score.as_mut() {
                *s -= 1.0;
            }
        }
        sort_best_first(&mut scored[..checked]);
    }
    Ok(scored)
}

/// How many of the best candidates are judged by what the phase after them can do.
const LOOK_AHEAD_CHECKED: usize = 4;
/// How many of the following phase's candidates are predicted on each one's outcome.
const LOOK_AHEAD_SAMPLE: usize = 12;

/// The phase after `kind` and the code it should give, when known: a cross under's lift after
/// its approach; otherwise the next statement's first phase.
fn follow_with_code(kind: &PhaseKind, needs: &Needs) -> Option<(PhaseKind, String)> {
    let next = follow_phase(kind, needs)?;
    match kind {
        PhaseKind::UnderApproach { .. } => Some((next, needs.after.clone())),
        _ => Some((next, needs.next_code.clone()?)),
    }
}

/// Judges the best few candidates by the rope they leave for the phase after them: a sample
/// of that phase's candidates is predicted from each one's predicted outcome, and the ones
/// that leave a rope nothing works on next lose to the ones that leave some way on. A crossing
/// made so that the next cannot be (a loop pulled small, the end laid pointing away) is a
/// dead end the phase's own score does not see.
fn look_ahead(
    model: &PlannerModel,
    kind: &PhaseKind,
    needs: &Needs,
    scored: &mut [Scored],
    threads: usize,
) {
    // Only where the following phase starts from this one's rope: a crossing phase is followed
    // by a pull or a lengthening, which change what the next statement starts from.
    if !matches!(
        kind,
        PhaseKind::Prepare | PhaseKind::UnderApproach { .. } | PhaseKind::Lengthen { .. }
    ) {
        return;
    }
    let Some((next, code)) = follow_with_code(kind, needs) else {
        return;
    };
    // Rounds: the best four not yet judged are judged and the list sorted again, until the
    // best four have all been judged (a candidate that leaves nothing workable sinks below
    // ones not yet looked at, which are then looked at in turn).
    for _round in 0..LOOK_AHEAD_ROUNDS {
        let top: Vec<usize> = (0..scored.len().min(LOOK_AHEAD_CHECKED))
            .filter(|&i| scored[i].score.is_some() && scored[i].ahead.is_none())
            .collect();
        if top.is_empty() {
            return;
        }
        let mut jobs: Vec<(usize, Candidate)> = Vec::new();
        for &i in &top {
            let Some(g) = scored[i].prediction.as_ref().and_then(|p| p.graph.as_ref()) else {
                continue;
            };
            let all = candidates(&next, g);
            let stride = all.len().div_ceil(LOOK_AHEAD_SAMPLE).max(1);
            jobs.extend(all.into_iter().step_by(stride).map(|c| (i, c)));
        }
        let results: Vec<(usize, bool)> = par_map(&jobs, threads, |(i, c)| {
            (*i, works_after(model, &scored[*i], &next, &code, c))
        });
        for &i in &top {
            let n = results.iter().filter(|(j, ok)| *j == i && *ok).count();
            let sampled = results.iter().filter(|(j, _)| *j == i).count();
            scored[i].ahead = Some((n, sampled));
            if let Some(s) = scored[i].score.as_mut() {
                *s += if n == 0 {
                    -1.5
                } else {
                    (n.min(3) as f64) / 3.0
                };
            }
        }
        sort_best_first(scored);
    }
}

/// How many times the best few are judged by the phase after them.
const LOOK_AHEAD_ROUNDS: usize = 3;

/// Whether candidate `c` of the phase after is predicted to give `code` on the rope `s` is
/// predicted to leave.
fn works_after(
    model: &PlannerModel,
    s: &Scored,
    next: &PhaseKind,
    code: &str,
    c: &Candidate,
) -> bool {
    let Some(p) = s.prediction.as_ref() else {
        return false;
    };
    let Some(g) = p.graph.as_ref() else {
        return false;
    };
    if c.commands.is_empty() {
        return g.gauss_code() == code;
    }
    predict(&with_carry(model, c), &p.world, g, &p.state, &c.commands)
        .ok()
        .and_then(|q| score(next, code, &Needs::default(), g, c, &q).ok())
        .is_some()
}

/// `f` over `items` on up to `threads` threads, in order (each thread takes a contiguous
/// chunk). A thread that panicked contributes nothing.
fn par_map<T: Sync, R: Send>(items: &[T], threads: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let chunk = items.len().div_ceil(threads.max(1)).max(1);
    std::thread::scope(|sc| {
        let handles: Vec<_> = items
            .chunks(chunk)
            .map(|part| {
                let f = &f;
                sc.spawn(move || part.iter().map(f).collect::<Vec<_>>())
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    })
}

/// Sorts scored candidates best first, the unworkable last (stable: ties keep their order).
fn sort_best_first(scored: &mut [Scored]) {
    scored.sort_by(|a, b| {
        b.score
            .unwrap_or(f64::NEG_INFINITY)
            .total_cmp(&a.score.unwrap_or(f64::NEG_INFINITY))
    });
}

/// Runs a compiled segment-level program closed-loop on `cell`.
pub fn tie(
    cell: &mut ArmWorkcell,
    compiled: &Compiled,
    description: CellDescription,
    options: &TieOptions,
    mut report: impl FnMut(TieEvent<'_>),
) -> TieOutcome {
    let model = planner_model(cell, description);
    let mut out = TieOutcome {
        statements: Vec::new(),
        failure: None,
        final_code: None,
        intended_code: compiled.final_gauss_code.clone(),
    };
    // A bight has no realisation here yet: refuse before the arm moves, naming the line.
    if let Err(why) = compiled.closed_loop_refusal() {
        let line = compiled.statements.first().map_or(0, |s| s.line);
        out.failure = Some((line, TieFailure::NoRealisation { why }));
        return out;
    }
    let mut recoveries = 0;
    let mut fresh: Option<KnotGraph> = None;
    let plan = statement_plans(compiled, options.prepare);
    for st in &plan {
        let mut rep = StatementReport {
            line: st.line,
            text: st.text.clone(),
            intended_code: st.after.clone(),
            observed_code: None,
            attempts: Vec::new(),
            recoveries: 0,
        };
        let result = run_statement(
            cell,
            &model,
            options,
            st,
            &mut rep,
            &mut fresh,
            &mut recoveries,
            &mut report,
        );
        out.statements.push(rep);
        if let Err(f) = result {
            out.failure = Some((st.line, f));
            return out;
        }
    }
    let last = match fresh.take() {
        Some(g) => Ok(g),
        None => look(cell, 0, &mut report),
    };
    match last {
        Ok(g) => out.final_code = Some(g.gauss_code()),
        Err(f) => out.failure = Some((plan.last().map_or(0, |p| p.line), f)),
    }
    out
}

/// Takes an image; a failed trace is retried once (the rope settles further).
fn look(
    cell: &mut ArmWorkcell,
    line: usize,
    report: &mut impl FnMut(TieEvent<'_>),
) -> Result<KnotGraph, TieFailure> {
    let mut last = String::new();
    for _ in 0..2 {
        let r = cell.execute(&Command::Create);
        report(TieEvent::Look { line, result: &r });
        match r {
            Ok(ex) => {
                if let Some(f) = ex.frame {
                    return Ok(f.graph);
                }
            }
            Err(e) => last = e.to_string(),
        }
    }
    Err(TieFailure::VisionUnsure { why: last })
}

/// The predicted codes of the candidates, most common first, for a failure report.
pub(super) fn predicted_histogram(ranked: &[Scored]) -> String {
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    for s in ranked {
        let k = match &s.prediction {
            // The reason without its numbers, so like refusals count together.
            None => format!(
                "unplannable ({})",
                s.unplannable
                    .as_deref()
                    .unwrap_or("?")
                    .split(|c: char| c.is_ascii_digit() || c == '(')
                    .filter(|w| w.trim().len() > 2)
                    .collect::<Vec<_>>()
                    .join("…")
            ),
            Some(p) => p.gauss_code().map_or("degenerate".into(), |c| {
                if c.is_empty() {
                    "no crossing".into()
                } else {
                    c
                }
            }),
        };
        *counts.entry(k).or_default() += 1;
    }
    let mut v: Vec<_> = counts.into_iter().collect();
    v.sort_by_key(|e| std::cmp::Reverse(e.1));
    v.iter()
        .map(|(k, n)| format!("{n}× {k}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// With `KNOTWORK_TIE_DEBUG=DIR`: the latest image with the best three predicted ropes drawn
/// over it (green, yellow, red), one picture per phase try, for looking at what the planner
/// expected.
fn debug_picture(
    cell: &ArmWorkcell,
    observed: &KnotGraph,
    ranked: &[Scored],
    dir: &std::path::Path,
    line: usize,
    kind: &PhaseKind,
) {
    use crate::cell::Workcell;
    let Some(frame) = cell.frame() else { return };
    let mut img = crate::cell::overlay::draw_graph(&frame.image, &frame.graph);
    let colours = [[40, 220, 40], [240, 220, 30], [230, 40, 40]];
    for (s, c) in ranked.iter().zip(colours) {
        if let Some(p) = &s.prediction {
            let px: Vec<_> = p
                .world
                .centerline()
                .iter()
                .filter_map(|q| frame.camera.project(q))
                .collect();
            crate::cell::overlay::polyline(&mut img, &px, c);
        }
    }
    let _ = std::fs::create_dir_all(dir);
    let n = std::fs::read_dir(dir).map_or(0, |d| d.count());
    let name = format!(
        "{n:03}-line{line}-{}.png",
        kind.describe().replace([' ', ':'], "_")
    );
    let _ = img.save(dir.join(name));
    let lengths: Vec<String> = observed
        .segments
        .iter()
        .map(|s| format!("{}:{:.0}", s.index, s.length() * 100.0))
        .collect();
    let header = format!(
        "observed {} | segments (cm) {} | smallest loop {:.0} cm, roundness {:.2}",
        observed.gauss_code(),
        lengths.join(" "),
        smallest_loop(observed) * 100.0,
        loop_roundness(observed)
    );
    let text: Vec<String> = std::iter::once(header)
        .chain(ranked.iter().map(|s| {
            let stats = s.prediction.as_ref().map(|p| &p.world.stats);
            let end = s
                .prediction
                .as_ref()
                .and_then(|p| p.graph.as_ref())
                .map(tip);
            let goal = s.candidate.tip_goal;
            let to_mm =
                |t: crate::geometry::P2| ((t.x * 1e3).round() / 1e3, (t.y * 1e3).round() / 1e3);
            format!(
                "{:?} {:?} {} | slips {} jams {} | tip {:?} goal {:?}{}{}",
                s.score,
                s.prediction.as_ref().and_then(|p| p.gauss_code()),
                s.candidate.choice,
                stats.map_or(0, |t| t.slips),
                stats.map_or(0, |t| t.jams),
                end.map(to_mm),
                goal.map(to_mm),
                s.rejected.map_or(String::new(), |r| format!(" | {r}")),
                s.ahead
                    .map_or(String::new(), |(n, of)| format!(" | next phase {n}/{of}")),
            )
        }))
        .collect();
    let _ = std::fs::write(dir.join(format!("{n:03}-ranked.txt")), text.join("\n"));
}

/// Drags rope that drifted out of reach back into the working area, keeping its code; true
/// when the rope is then as it was (by its code).
#[allow(clippy::too_many_arguments)]
fn bring_back(
    cell: &mut ArmWorkcell,
    model: &PlannerModel,
    options: &TieOptions,
    code_now: &str,
    observed: &KnotGraph,
    line: usize,
    rep: &mut StatementReport,
    fresh: &mut Option<KnotGraph>,
    report: &mut impl FnMut(TieEvent<'_>),
) -> Result<bool, TieFailure> {
    let kind = PhaseKind::Prepare;
    let Ok(ranked) = rank(
        model,
        &kind,
        code_now,
        &Needs::default(),
        observed,
        &cell.arm_state(),
        options.threads,
    ) else {
        return Ok(false);
    };
    let Some(best) = ranked.into_iter().next().filter(|b| b.score.is_some()) else {
        return Ok(false);
    };
    execute_candidate(cell, &best.candidate, line, report)
        .map_err(|e| TieFailure::Cell { why: e.to_string() })?;
    let seen = look(cell, line, report)?;
    let code = seen.gauss_code();
    *fresh = Some(seen);
    let ok = code == code_now;
    rep.attempts.push(Attempt {
        phase: "bring the rope back into reach".into(),
        choice: best.candidate.choice.clone(),
        commands: best
            .candidate
            .commands
            .iter()
            .map(|c| c.to_string())
            .collect(),
        candidates: 0,
        predicted_ok: 1,
        predicted_code: best.prediction.as_ref().and_then(|p| p.gauss_code()),
        observed_code: Some(code),
        outcome: if ok {
            "as intended".into()
        } else {
            "the rope changed".into()
        },
    });
    if let Some(a) = rep.attempts.last() {
        report(TieEvent::Attempt { line, attempt: a });
    }
    Ok(ok)
}

/// Carries the rope back after an attempt that went wrong; true when the rope is then as it
/// was before the attempt (by its code).
#[allow(clippy::too_many_arguments)]
fn undo_attempt(
    cell: &mut ArmWorkcell,
    model: &PlannerModel,
    options: &TieOptions,
    kind: &PhaseKind,
    from_code: &str,
    now: &KnotGraph,
    before: &KnotGraph,
    attempted: &[Command],
    line: usize,
    rep: &mut StatementReport,
    fresh: &mut Option<KnotGraph>,
    report: &mut impl FnMut(TieEvent<'_>),
) -> Result<bool, TieFailure> {
    let cands = super::realise::undo(now, attempted, before);
    let Ok(ranked) = rank_these(
        model,
        kind,
        from_code,
        &Needs::default(),
        now,
        &cell.arm_state(),
        options.threads,
        cands,
    ) else {
        return Ok(false);
    };
    let Some(best) = ranked.into_iter().next() else {
        return Ok(false);
    };
    let cmds = &best.candidate.commands;
    if best.score.is_none() {
        return Ok(false);
    }
    let mut attempt = Attempt {
        phase: format!("undo: {}", kind.describe()),
        choice: best.candidate.choice.clone(),
        commands: cmds.iter().map(|c| c.to_string()).collect(),
        candidates: 0,
        predicted_ok: usize::from(best.score.is_some()),
        predicted_code: best.prediction.as_ref().and_then(|p| p.gauss_code()),
        observed_code: None,
        outcome: String::new(),
    };
    execute_candidate(cell, &best.candidate, line, report)
        .map_err(|e| TieFailure::Cell { why: e.to_string() })?;
    let seen = look(cell, line, report)?;
    let code = seen.gauss_code();
    *fresh = Some(seen);
    attempt.observed_code = Some(code.clone());
    let ok = code == from_code;
    attempt.outcome = if ok {
        "undone".into()
    } else {
        "not undone".into()
    };
    report(TieEvent::Attempt {
        line,
        attempt: &attempt,
    });
    rep.attempts.push(attempt);
    Ok(ok)
}

/// The run's statements as phases, with what each needs of the rope it leaves; preparation
/// first where asked.
pub(super) fn statement_plans(compiled: &Compiled, prepare: bool) -> Vec<StatementPlan> {
    // The segment each statement's next crosses, numbered as the rope is after it.
    let next_targets: Vec<Option<usize>> = (0..compiled.statements.len())
        .map(|k| {
            compiled.statements.get(k + 1).map(|n| match n.action {
                IntentAction::Cross { target, .. } => target,
                IntentAction::Extend { .. } => n.segments_before.saturating_sub(1),
            })
        })
        .collect();
    // Only toward a segment the end is next carried over: drawn round toward one it is to
    // pass under (the standing part, after the figure eight's first statement) it swings
    // back across its own loop and pulls it out (4 of 4 tries on nylon-12mm, seeds 1003 and
    // 1004); the approach lays it beside that segment anyway.
    let toward = |k: usize| match compiled.statements.get(k + 1).map(|n| &n.action) {
        Some(IntentAction::Cross {
            target,
            layer: crate::lang::segment::Layer::Over,
            ..
        }) => Some(*target),
        _ => None,
    };
    let phases_of = |k: usize| {
        let st = &compiled.statements[k];
        match st.action {
            IntentAction::Cross {
                layer,
                from,
                target,
                ..
            } => cross_phases(layer, from, target, st.tail_after, toward(k)),
            IntentAction::Extend { amount, curving } => {
                vec![PhaseKind::Extend { amount, curving }]
            }
        }
    };
    let first_phases: Vec<PhaseKind> = (0..compiled.statements.len())
        .filter_map(|k| phases_of(k).first().copied())
        .collect();
    let first_codes: Vec<String> = compiled
        .statements
        .iter()
        .zip(&first_phases)
        .map(|(st, k)| {
            phase_codes(k, &st.gauss_before, &st.gauss_after)
                .1
                .to_string()
        })
        .collect();
    let mut plan: Vec<StatementPlan> = Vec::new();
    if prepare {
        plan.push(StatementPlan {
            line: 0,
            text: "prepare".into(),
            before: String::new(),
            after: String::new(),
            needs: Needs {
                tail: 1.0,
                next_target: None,
                next_phase: first_phases.first().copied(),
                next_code: first_codes.first().cloned(),
                after: String::new(),
            },
            phases: vec![PhaseKind::Prepare],
        });
    }
    for (k, st) in compiled.statements.iter().enumerate() {
        let next_target = next_targets[k];
        let phases = phases_of(k);
        plan.push(StatementPlan {
            line: st.line,
            text: st.text.clone(),
            before: st.gauss_before.clone(),
            after: st.gauss_after.clone(),
            needs: Needs {
                tail: st.tail_after,
                next_target,
                next_phase: first_phases.get(k + 1).copied(),
                next_code: first_codes.get(k + 1).cloned(),
                after: st.gauss_after.clone(),
            },
            phases,
        });
    }
    plan
}

/// A statement as the interpreter runs it.
pub(super) struct StatementPlan {
    pub line: usize,
    pub text: String,
    pub before: String,
    pub after: String,
    pub needs: Needs,
    pub phases: Vec<PhaseKind>,
}

#[allow(clippy::too_many_arguments)]
fn run_statement(
    cell: &mut ArmWorkcell,
    model: &PlannerModel,
    options: &TieOptions,
    st: &StatementPlan,
    rep: &mut StatementReport,
    fresh: &mut Option<KnotGraph>,
    recoveries: &mut usize,
    report: &mut impl FnMut(TieEvent<'_>),
) -> Result<(), TieFailure> {
    let (line, before, after, phases) =
        (st.line, st.before.as_str(), st.after.as_str(), &st.phases);
    let mut restarts = 0;
    'statement: loop {
        let mut i = 0;
        while i < phases.len() {
            let kind = &phases[i];
            let (from_code, target) = phase_codes(kind, before, after);
            let mut tried = 0;
            loop {
                // The look that ended the last attempt is the rope as it lies now.
                let mut observed = match fresh.take() {
                    Some(g) => g,
                    None => look(cell, line, report)?,
                };
                if observed.gauss_code() != from_code {
                    // A second look tells a misread from a rope that changed.
                    observed = look(cell, line, report)?;
                }
                let seen = observed.gauss_code();
                // A rope that starts with crossings (an unknot lying over itself) is drawn out
                // by the preparation to none: the preparation starts from whatever is seen.
                let start_here = matches!(kind, PhaseKind::Prepare) && seen != from_code;
                let from_code: &str = if start_here { &seen } else { from_code };
                if seen != from_code {
                    if i > 0 && seen == before && restarts < options.restarts_per_statement {
                        restarts += 1;
                        *recoveries += 1;
                        rep.recoveries += 1;
                        continue 'statement;
                    }
                    rep.observed_code = Some(seen.clone());
                    return Err(TieFailure::classify(from_code, target, &seen));
                }
                // Pulling the end on is for margin: where the end already lies well under (a
                // few centimetres past the crossing), the pull is skipped, since every pull
                // risks drawing it back out.
                let optional = matches!(
                    kind,
                    PhaseKind::UnderPull { .. } | PhaseKind::Lengthen { .. }
                ) && seen == target;
                if phase_not_needed(kind, &observed, target) {
                    break;
                }
                let ranked = match rank(
                    model,
                    kind,
                    target,
                    &st.needs,
                    &observed,
                    &cell.arm_state(),
                    options.threads,
                ) {
                    Ok(r) => r,
                    Err(why) => {
                        if let Some(dir) = std::env::var_os("KNOTWORK_TIE_DEBUG") {
                            let dir = std::path::Path::new(&dir);
                            debug_picture(cell, &observed, &[], dir, line, kind);
                        }
                        // The end is under already; pulling on is only for margin.
                        if optional {
                            break;
                        }
                        return Err(TieFailure::NoRealisation { why });
                    }
                };
                let total = ranked.len();
                let ok = ranked.iter().filter(|s| s.score.is_some()).count();
                if let Some(dir) = std::env::var_os("KNOTWORK_TIE_DEBUG") {
                    debug_picture(
                        cell,
                        &observed,
                        &ranked,
                        std::path::Path::new(&dir),
                        line,
                        kind,
                    );
                }
                // Skip the ones already tried (by their choice words) on this rope.
                let histogram = predicted_histogram(&ranked);
                let Some(best) = ranked.into_iter().next() else {
                    return Err(TieFailure::NoRealisation {
                        why: "no candidates".into(),
                    });
                };
                if best.score.is_none() {
                    if optional {
                        break;
                    }
                    // Nothing can be grasped where it lies: the rope drifted out of the arm's
                    // reach. Drag it back (keeping its code) and try the phase again.
                    let out_of_reach = total > 0 && ok == 0 && histogram.contains("reach");
                    if out_of_reach
                        && tried < options.tries_per_phase
                        && *recoveries < options.recoveries_per_program
                    {
                        tried += 1;
                        *recoveries += 1;
                        rep.recoveries += 1;
                        if bring_back(
                            cell, model, options, from_code, &observed, line, rep, fresh, report,
                        )? {
                            continue;
                        }
                    }
                    return Err(TieFailure::NoRealisation {
                        why: format!(
                            "none of {total} candidates for `{}` was predicted to give {target:?} (predicted: {})",
                            kind.describe(),
                            histogram
                        ),
                    });
                }
                let mut attempt = Attempt {
                    phase: kind.describe(),
                    choice: best.candidate.choice.clone(),
                    commands: best
                        .candidate
                        .commands
                        .iter()
                        .map(|c| c.to_string())
                        .collect(),
                    candidates: total,
                    predicted_ok: ok,
                    predicted_code: best.prediction.as_ref().and_then(|p| p.gauss_code()),
                    observed_code: None,
                    outcome: String::new(),
                };
                let cmds = &best.candidate.commands;
                if let Err(e) = execute_candidate(cell, &best.candidate, line, report) {
                    attempt.outcome = format!("refused: {e}");
                    report(TieEvent::Attempt {
                        line,
                        attempt: &attempt,
                    });
                    rep.attempts.push(attempt);
                    return Err(TieFailure::Cell { why: e.to_string() });
                }
                let now = look(cell, line, report)?;
                let code = now.gauss_code();
                *fresh = Some(now.clone());
                attempt.observed_code = Some(code.clone());
                rep.observed_code = Some(code.clone());
                let misplaced = match *kind {
                    PhaseKind::UnderApproach {
                        from,
                        target: segment,
                    } => end_beside(&now, from, segment)
                        .is_none()
                        .then_some(TieFailure::EndNotPlaced { segment }),
                    _ => None,
                };
                let done = code == target && misplaced.is_none();
                let failure = || {
                    misplaced
                        .clone()
                        .filter(|_| code == target)
                        .unwrap_or_else(|| TieFailure::classify(from_code, target, &code))
                };
                attempt.outcome = if done {
                    "as intended".into()
                } else {
                    failure().to_string()
                };
                report(TieEvent::Attempt {
                    line,
                    attempt: &attempt,
                });
                rep.attempts.push(attempt);
                if done {
                    break;
                }
                tried += 1;
                let can_retry =
                    tried < options.tries_per_phase && *recoveries < options.recoveries_per_program;
                if code == from_code && can_retry {
                    *recoveries += 1;
                    rep.recoveries += 1;
                    continue;
                }
                if i > 0
                    && code == before
                    && restarts < options.restarts_per_statement
                    && *recoveries < options.recoveries_per_program
                {
                    restarts += 1;
                    *recoveries += 1;
                    rep.recoveries += 1;
                    continue 'statement;
                }
                // Undo: carry the rope back the way it came, then try the phase again.
                if can_retry {
                    *recoveries += 1;
                    rep.recoveries += 1;
                    let undone = undo_attempt(
                        cell, model, options, kind, from_code, &now, &observed, cmds, line, rep,
                        fresh, report,
                    )?;
                    if undone {
                        continue;
                    }
                }
                return Err(failure());
            }
            i += 1;
        }
        return Ok(());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failures_are_told_by_comparing_codes() {
        let before = "U1+ O1+";
        let after = "O1+ U2+ O2+ U1+";
        assert_eq!(
            TieFailure::classify(before, after, before),
            TieFailure::CrossingNotMade
        );
        assert_eq!(
            TieFailure::classify(before, after, ""),
            TieFailure::CrossingPulledOut
        );
        assert_eq!(
            TieFailure::classify(before, after, "O1+ U2+ O3- O2+ U1+ U3-"),
            TieFailure::ExtraCrossing
        );
        assert_eq!(
            TieFailure::classify(before, after, "O1+ U2- O2- U1+"),
            TieFailure::MadeOtherWay
        );
    }

    #[test]
    fn phases_start_and_end_where_the_statement_says() {
        let from = crate::lang::segment::Side::Left;
        let (b, a) = ("U1+ O1+", "O1+ U2+ O2+ U1+");
        assert_eq!(
            phase_codes(&PhaseKind::UnderApproach { from, target: 0 }, b, a),
            (b, b)
        );
        assert_eq!(
            phase_codes(&PhaseKind::UnderLift { from, target: 0 }, b, a),
            (b, a)
        );
        assert_eq!(
            phase_codes(&PhaseKind::UnderPull { from, target: 0 }, b, a),
            (a, a)
        );
        assert_eq!(
            phase_codes(&PhaseKind::CrossOver { from, target: 0 }, b, a),
            (b, a)
        );
    }

    /// A loop (trochoid) lying from x = -0.3 with its crossing near x = -0.12, then running
    /// on to x = `to`.
    fn looped(to: f64) -> KnotGraph {
        use crate::geometry::P3;
        let n = 400;
        let pts: Vec<P3> = (0..=n)
            .map(|i| {
                let u = std::f64::consts::PI * (1.0 + 2.0 * i as f64 / n as f64);
                let x =
                    -0.3 + (to + 0.3) * (u - std::f64::consts::PI) / (2.0 * std::f64::consts::PI);
                P3::new(
                    x - 0.08 * u.sin(),
                    -0.08 * u.cos(),
                    0.003 + 0.002 * i as f64 / n as f64,
                )
            })
            .collect();
        KnotGraph::from_centerline(&pts).unwrap()
    }

    #[test]
    fn an_end_laid_nearer_the_free_end_along_the_segment_encloses_less_rope() {
        use crate::geometry::P3;
        // A standing part along +x, then the end turned back above it: its tip lies 3 cm
        // beside the standing part, over a point `at` along it.
        let laid = |at: f64| {
            let mut pts: Vec<P3> = (0..=120)
                .map(|i| P3::new(-0.4 + 0.005 * i as f64, 0.0, 0.003))
                .collect();
            pts.extend((1..20).map(|k| {
                let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 20.0;
                P3::new(0.2 + 0.015 * a.cos(), 0.015 + 0.015 * a.sin(), 0.003)
            }));
            let back = ((0.2 - at) / 0.005) as usize;
            pts.extend((0..=back).map(|i| P3::new(0.2 - 0.005 * i as f64, 0.03, 0.003)));
            KnotGraph::from_centerline(&pts).unwrap()
        };
        let near = laid(0.1);
        let far = laid(-0.2);
        assert!(near.crossings.is_empty() && far.crossings.is_empty());
        let a = rope_to_come_beyond(&near, 0).unwrap();
        let b = rope_to_come_beyond(&far, 0).unwrap();
        // Beside x = 0.1 the crossing would close 10 cm of standing part, the 4.7 cm bend and
        // the 10 cm back: about 25 cm; beside x = -0.2, 30 cm more each way.
        assert!((a - 0.247).abs() < 0.02, "{a}");
        assert!((b - a - 0.6).abs() < 0.03, "{a} {b}");
    }

    #[test]
    fn a_lengthening_also_draws_the_end_round_toward_the_next_statements_segment() {
        let g = looped(0.2);
        assert_eq!(g.crossings.len(), 1);
        let last = g.segments.len() - 1;
        let crossing = top(&g.segments[last].contour.points()[0]);
        let plain = candidates(
            &PhaseKind::Lengthen {
                fraction: 0.9,
                toward: None,
            },
            &g,
        );
        let aimed = candidates(
            &PhaseKind::Lengthen {
                fraction: 0.9,
                toward: Some(1),
            },
            &g,
        );
        assert!(!plain.is_empty());
        assert!(plain.iter().all(|c| !c.choice.contains("toward")));
        let round: Vec<_> = aimed
            .iter()
            .filter(|c| c.choice.contains("round toward"))
            .collect();
        assert!(round.len() >= 3, "{}", round.len());
        // Each such end is laid on a line from the crossing to a point of the loop.
        let loop_pts: Vec<_> = g.segments[1].contour.points().iter().map(top).collect();
        for c in round {
            let goal = c.tip_goal.unwrap();
            let d = (goal - crossing).normalize();
            let best = loop_pts
                .iter()
                .filter_map(|q| (q - crossing).try_normalize(1e-6))
                .map(|e| d.dot(&e))
                .fold(-1.0f64, f64::max);
            assert!(best > 0.999, "{}: {best}", c.choice);
        }
    }

    #[test]
    fn the_next_statements_segment_counts_only_where_the_arm_can_work_at_it() {
        let g = looped(0.2);
        assert_eq!(g.crossings.len(), 1, "{}", g.gauss_code());
        // The standing part runs from x = -0.3 to the crossing: what counts is the part in
        // reach and 4 cm clear of the crossing.
        let standing = workable_length(&g, 0);
        let whole = g.segments[0].length();
        assert!(
            standing > 0.0 && standing < whole - 0.04,
            "{standing} of {whole}"
        );
        // Moved beyond the arm altogether (to the view's far side), nothing of it counts.
        let far: Vec<_> = g
            .centerline
            .points()
            .iter()
            .map(|p| crate::geometry::P3::new(p.x, p.y + 0.36, p.z))
            .collect();
        let g_far = KnotGraph::from_centerline(&far).unwrap();
        assert!(workable_length(&g_far, 0) < 1e-9);
    }

    #[test]
    fn a_rope_carried_out_of_view_or_off_the_table_is_never_a_good_prediction() {
        assert!(stays_in_view(&looped(0.2)));
        assert!(!stays_in_view(&looped(0.5)), "the end lies beyond x = 0.43");
        let fallen: Vec<_> = looped(0.2)
            .centerline
            .points()
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let z = if i > 380 { -0.05 } else { p.z };
                crate::geometry::P3::new(p.x, p.y, z)
            })
            .collect();
        assert!(!stays_in_view(
            &KnotGraph::from_centerline(&fallen).unwrap()
        ));
    }

    #[test]
    fn pulls_and_lengthenings_are_skipped_where_the_rope_needs_none() {
        let g = looped(0.2);
        let code = g.gauss_code();
        let tail = g.segments.last().unwrap().length();
        let total = g.centerline.length();
        let from = crate::lang::segment::Side::Left;
        // The end lies well past its crossing: no pull.
        assert!(tail > PULL_UNLESS_M);
        assert!(phase_not_needed(
            &PhaseKind::UnderPull { from, target: 0 },
            &g,
            &code
        ));
        // Needing less tail than lies there: no lengthening; needing twice as much: one.
        let enough = PhaseKind::Lengthen {
            fraction: 0.5 * tail / total,
            toward: None,
        };
        let short = PhaseKind::Lengthen {
            fraction: 2.0 * tail / total,
            toward: None,
        };
        assert!(phase_not_needed(&enough, &g, &code));
        assert!(!phase_not_needed(&short, &g, &code));
        assert!(!phase_not_needed(
            &PhaseKind::CrossOver { from, target: 0 },
            &g,
            &code
        ));
    }

    #[test]
    fn every_statement_knows_the_phase_that_follows_it() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/programs/figure7-figure-eight.seg"
        ))
        .unwrap();
        let compiled = crate::lang::segment_compile::compile_text(&text, "f.seg").unwrap();
        let plan = statement_plans(&compiled, true);
        assert_eq!(plan.len(), 5);
        assert_eq!(plan[0].phases, vec![PhaseKind::Prepare]);
        use crate::lang::segment::Side;
        // Statement 1 is followed by a cross under the standing part (segment 0) from right.
        assert_eq!(
            plan[1].needs.next_phase,
            Some(PhaseKind::UnderApproach {
                from: Side::Right,
                target: 0
            })
        );
        assert_eq!(plan[1].needs.next_target, Some(0));
        assert_eq!(
            plan[0]
                .needs
                .next_phase
                .map(|p| matches!(p, PhaseKind::CrossOver { .. })),
            Some(true)
        );
        assert_eq!(plan[4].needs.next_phase, None);
        // What the phase after each is judged by: preparation by the first crossing made;
        // statement 1 by the approach under the standing part (which leaves the code as it
        // is); statement 2 by the crossing over the loop; the last by nothing.
        assert_eq!(plan[0].needs.next_code.as_deref(), Some("U1+ O1+"));
        assert_eq!(plan[1].needs.next_code.as_deref(), Some("U1+ O1+"));
        assert_eq!(
            plan[2].needs.next_code.as_deref(),
            Some(compiled.statements[2].gauss_after.as_str())
        );
        assert_eq!(plan[4].needs.next_code, None);
        // A cross under's approach is judged by its lift, which gives the statement's code.
        let approach = plan[2].phases[0];
        assert!(matches!(approach, PhaseKind::UnderApproach { .. }));
        let (lift, code) = follow_with_code(&approach, &plan[2].needs).unwrap();
        assert!(matches!(lift, PhaseKind::UnderLift { .. }));
        assert_eq!(code, compiled.statements[1].gauss_after);
        assert_eq!(code, "O1+ U2+ O2+ U1+");
        // The end is drawn round toward the loop it is next carried over, never toward the
        // standing part it is next to pass under.
        let lengthen_of = |st: &StatementPlan| {
            st.phases.iter().find_map(|p| match p {
                PhaseKind::Lengthen { toward, .. } => Some(*toward),
                _ => None,
            })
        };
        assert_eq!(lengthen_of(&plan[1]), Some(None));
        assert_eq!(lengthen_of(&plan[2]), Some(Some(2)));
        assert_eq!(lengthen_of(&plan[3]), Some(None));
    }

    #[test]
    fn slack_is_the_rope_beyond_the_straight_line_between_a_segments_ends() {
        use crate::geometry::P3;
        let straight: Vec<P3> = (0..=100)
            .map(|i| P3::new(-0.2 + 0.004 * i as f64, 0.0, 0.003))
            .collect();
        let g = KnotGraph::from_centerline(&straight).unwrap();
        assert!(slack(&g, 0) < 1e-6);
        // A half circle of radius 10 cm: π r of rope between ends 2 r apart.
        let arc: Vec<P3> = (0..=200)
            .map(|i| {
                let a = std::f64::consts::PI * i as f64 / 200.0;
                P3::new(-0.1 * a.cos(), 0.1 * a.sin(), 0.003)
            })
            .collect();
        let g = KnotGraph::from_centerline(&arc).unwrap();
        let expected = (std::f64::consts::PI - 2.0) * 0.1;
        assert!((slack(&g, 0) - expected).abs() < 0.002, "{}", slack(&g, 0));
    }
}
