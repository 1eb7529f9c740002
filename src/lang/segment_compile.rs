//! Compiling the segment-level language to the parametric language, in the paper's two passes
//! (§6).
//!
//! **Pass 1** simulates the program on an *abstract knot*: the rope as the ordered list of its
//! passages through logical crossings, with every name bound to the stretch between two
//! boundaries (a passage or an end). A `cross` of stretch X puts a new passage inside X (in its
//! middle sub-segment, the one nearer the standing end on a tie) and another after every
//! existing passage (the free end's), and records which segment numbers the rope will have at
//! that moment.
//!
//! **Pass 2** gives every segment of the *final* abstract knot the same length (the paper:
//! "segments are assigned equal lengths") and, from those lengths, assigns the proportions and
//! distances of each grasp and move so the rope is long enough for the crossings still to come.
//!
//! The output is a parametric program (with comments naming each source statement) and the
//! signed Gauss code the finished rope should have, which a run compares with what vision sees
//! (the error detection the paper proposes in §7).
//!
//! Conventions: left/right are for someone standing on the crossed segment facing the free end;
//! `from left` brings the free end from that side to the other. The sign of the crossing follows
//! (over from left: +1; over from right: −1; under from left: −1; under from right: +1).

use super::diagnostic::{Diagnostic, Diagnostics, Severity};
use super::parametric::{Command, Direction, Program, SegmentPosition, Statement};
use super::segment::{Amount, Curve, Layer, SegProgram, SegStatement, Sharpness, Side};
use std::collections::BTreeMap;

/// A boundary of a named stretch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Boundary {
    StandingEnd,
    FreeEnd,
    Passage(usize),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct AbstractPassage {
    /// Unique, in creation order.
    id: usize,
    /// Crossing, in creation order (1-based).
    crossing: usize,
    over: bool,
    sign: i8,
}

/// The intended rope: passages in order from the standing end, and names.
#[derive(Clone, Debug, Default)]
pub struct AbstractKnot {
    passages: Vec<AbstractPassage>,
    names: BTreeMap<String, (Boundary, Boundary)>,
    crossings: usize,
}

impl AbstractKnot {
    fn new() -> Self {
        let mut k = AbstractKnot::default();
        k.names
            .insert("rope".into(), (Boundary::StandingEnd, Boundary::FreeEnd));
        k
    }

    fn index_of(&self, b: Boundary) -> isize {
        match b {
            Boundary::StandingEnd => -1,
            Boundary::FreeEnd => self.passages.len() as isize,
            Boundary::Passage(id) => self
                .passages
                .iter()
                .position(|p| p.id == id)
                .map_or(-1, |i| i as isize),
        }
    }

    /// The signed Gauss code, crossings renumbered in the order first met.
    pub fn gauss_code(&self) -> String {
        let mut renum: BTreeMap<usize, usize> = BTreeMap::new();
        let mut out = Vec::new();
        for p in &self.passages {
            let n = renum.len() + 1;
            let id = *renum.entry(p.crossing).or_insert(n);
            out.push(format!(
                "{}{}{}",
                if p.over { 'O' } else { 'U' },
                id,
                if p.sign > 0 { '+' } else { '-' }
            ));
        }
        out.join(" ")
    }

    /// Segment count now (2k + 1).
    pub fn segment_count(&self) -> usize {
        self.passages.len() + 1
    }

    /// Names in use, for error messages.
    fn name_list(&self) -> String {
        self.names.keys().cloned().collect::<Vec<_>>().join(", ")
    }
}

/// What pass 1 records about a `cross`, for pass 2.
#[derive(Clone, Debug)]
struct CrossStep {
    line: usize,
    text: String,
    layer: Layer,
    from: Side,
    curving: Option<Curve>,
    /// Passage ids existing just before the cross (in rope order).
    before: Vec<usize>,
    /// The new passages: on the crossed stretch, and the free end's.
    on_x: usize,
    on_end: usize,
}

#[derive(Clone, Debug)]
enum Step {
    Cross(CrossStep),
    Extend {
        line: usize,
        text: String,
        amount: Amount,
        curving: Option<Curve>,
        before: Vec<usize>,
    },
}

/// A compiled program.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// The parametric program; each statement's `line` is the segment-level source line.
    pub program: Program,
    /// Parametric text with a comment before each source statement's commands.
    pub text: String,
    /// The signed Gauss code the rope should have at the end.
    pub final_gauss_code: String,
    /// The intended Gauss code after each source statement.
    pub gauss_after: Vec<(usize, String)>,
    /// Each source statement as the interpreter needs it (pass 1's view of the rope then).
    pub statements: Vec<StatementIntent>,
}

/// What one segment-level statement asks of the rope, in the segment numbers the rope has
/// just before it runs: the closed-loop interpreter (`tying`) realises it on the rope as it
/// lies, instead of running pass 2's fixed commands.
#[derive(Clone, Debug, PartialEq)]
pub struct StatementIntent {
    /// Source line and the statement in words.
    pub line: usize,
    pub text: String,
    pub action: IntentAction,
    /// Segments the rope has before the statement (2k + 1).
    pub segments_before: usize,
    /// The intended signed Gauss code before and after the statement.
    pub gauss_before: String,
    pub gauss_after: String,
    /// The fraction of the rope that should lie beyond the free end's newest crossing once
    /// the statement is done, so the statements still to come have rope (pass 2's equal
    /// final segments); for `extend`, the fraction before it.
    pub tail_after: f64,
}

/// The action of a statement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntentAction {
    /// Carry the free end over or under segment `target` (numbered before the statement),
    /// coming from `from` (for someone on `target` facing the free end).
    Cross {
        layer: Layer,
        from: Side,
        curving: Option<Curve>,
        target: usize,
    },
    /// Lengthen and shape the last segment.
    Extend {
        amount: Amount,
        curving: Option<Curve>,
    },
}

fn sign_of(layer: Layer, from: Side) -> i8 {
    match (layer, from) {
        (Layer::Over, Side::Left) | (Layer::Under, Side::Right) => 1,
        _ => -1,
    }
}

fn describe(st: &SegStatement) -> String {
    match st {
        SegStatement::Cross {
            layer,
            segment,
            from,
            curving,
            creating,
            splitting,
        } => {
            let mut s = format!(
                "cross {} {segment} from {}",
                if *layer == Layer::Over {
                    "over"
                } else {
                    "under"
                },
                side_word(*from)
            );
            if let Some(c) = curving {
                s += &format!(" curving {}", curve_words(c));
            }
            if let Some(e) = creating {
                s += &format!(" creating {e}");
            }
            if let Some((l, r)) = splitting {
                s += &format!(" splitting {l} {r}");
            }
            s
        }
        SegStatement::Extend { amount, curving } => {
            let mut s = "extend".to_string();
            s += match amount {
                Amount::ALittle => " a little",
                Amount::ALot => " a lot",
                Amount::Normal => "",
            };
            if let Some(c) = curving {
                s += &format!(" curving {}", curve_words(c));
            }
            s
        }
    }
}

fn side_word(s: Side) -> &'static str {
    if s == Side::Left { "left" } else { "right" }
}

fn curve_words(c: &Curve) -> String {
    let sharp = match c.sharpness {
        Sharpness::Widely => "widely ",
        Sharpness::Sharply => "sharply ",
        Sharpness::Normally => "",
    };
    format!("{sharp}{}", side_word(c.side))
}

/// Pass 1's result: the final abstract knot, the steps, and the Gauss code after each line.
type Pass1 = (
    AbstractKnot,
    Vec<Step>,
    Vec<(usize, String)>,
    Vec<StatementIntent>,
);

/// Pass 1: simulate on the abstract knot.
fn pass1(p: &SegProgram, path: &str, source: &str) -> Result<Pass1, Diagnostics> {
    let mut k = AbstractKnot::new();
    let mut steps = Vec::new();
    let mut after = Vec::new();
    let mut intents = Vec::new();
    let mut errors = Vec::new();
    let mut next_id = 0;
    for st in &p.statements {
        let text = describe(&st.statement);
        let gauss_before = k.gauss_code();
        let segments_before = k.segment_count();
        let action;
        match &st.statement {
            SegStatement::Cross {
                layer,
                segment,
                from,
                curving,
                creating,
                splitting,
            } => {
                let Some(&(a, b)) = k.names.get(segment) else {
                    let source_line = source
                        .split('\n')
                        .nth(st.line - 1)
                        .unwrap_or("")
                        .trim_end_matches('\r')
                        .to_string();
                    let column = source_line
                        .find(segment.as_str())
                        .map_or(st.column, |c| source_line[..c].chars().count() + 1);
                    errors.push(Diagnostic {
                        severity: Severity::Error,
                        line: st.line,
                        column,
                        width: segment.chars().count(),
                        message: format!(
                            "no segment is named `{segment}`; the names so far are {}",
                            k.name_list()
                        ),
                        source_line,
                    });
                    continue;
                };
                let before: Vec<usize> = k.passages.iter().map(|p| p.id).collect();
                let (ia, ib) = (k.index_of(a), k.index_of(b));
                // Sub-segments of the stretch: between consecutive boundaries ia, interior…, ib.
                let interior = (ib - ia - 1).max(0) as usize;
                let j = interior / 2; // middle sub-segment, nearer the standing end on a tie
                let insert_at = (ia + 1) as usize + j;
                action = IntentAction::Cross {
                    layer: *layer,
                    from: *from,
                    curving: *curving,
                    target: insert_at,
                };
                k.crossings += 1;
                let sign = sign_of(*layer, *from);
                let on_x = next_id;
                let on_end = next_id + 1;
                next_id += 2;
                let crossing = k.crossings;
                k.passages.insert(
                    insert_at,
                    AbstractPassage {
                        id: on_x,
                        crossing,
                        over: *layer == Layer::Under,
                        sign,
                    },
                );
                k.passages.push(AbstractPassage {
                    id: on_end,
                    crossing,
                    over: *layer == Layer::Over,
                    sign,
                });
                let forward_end = if b == Boundary::FreeEnd {
                    Boundary::Passage(on_end)
                } else {
                    b
                };
                let (toward_standing, toward_free) = (
                    (a, Boundary::Passage(on_x)),
                    (Boundary::Passage(on_x), forward_end),
                );
                if let Some((l, r)) = splitting {
                    let (left, right) = if *from == Side::Left {
                        (toward_free, toward_standing)
                    } else {
                        (toward_standing, toward_free)
                    };
                    k.names.insert(l.clone(), left);
                    k.names.insert(r.clone(), right);
                }
                if let Some(e) = creating {
                    k.names
                        .insert(e.clone(), (Boundary::Passage(on_end), Boundary::FreeEnd));
                }
                steps.push(Step::Cross(CrossStep {
                    line: st.line,
                    text,
                    layer: *layer,
                    from: *from,
                    curving: *curving,
                    before,
                    on_x,
                    on_end,
                }));
            }
            SegStatement::Extend { amount, curving } => {
                action = IntentAction::Extend {
                    amount: *amount,
                    curving: *curving,
                };
                let before = k.passages.iter().map(|p| p.id).collect();
                steps.push(Step::Extend {
                    line: st.line,
                    text,
                    amount: *amount,
                    curving: *curving,
                    before,
                });
            }
        }
        after.push((st.line, k.gauss_code()));
        intents.push(StatementIntent {
            line: st.line,
            text: describe(&st.statement),
            action,
            segments_before,
            gauss_before,
            gauss_after: k.gauss_code(),
            tail_after: 1.0,
        });
    }
    if errors.is_empty() {
        Ok((k, steps, after, intents))
    } else {
        Err(Diagnostics {
            path: path.into(),
            items: errors,
        })
    }
}

/// Pass 2's view of the rope at one moment: the final (equal-length) arc-length position of
/// every passage existing then, so segment numbers and proportions can be computed.
struct Moment<'a> {
    /// Final positions (0..1) of the passages existing now, in rope order.
    cuts: Vec<f64>,
    pos: &'a BTreeMap<usize, f64>,
}

impl<'a> Moment<'a> {
    fn new(ids: &[usize], pos: &'a BTreeMap<usize, f64>) -> Self {
        let mut cuts: Vec<f64> = ids.iter().map(|i| pos[i]).collect();
        cuts.sort_by(f64::total_cmp);
        Moment { cuts, pos }
    }
    /// The segment containing final position `s`, its proportion there, and its length.
    fn locate(&self, s: f64) -> (SegmentPosition, f64) {
        let seg = self.cuts.iter().filter(|c| **c <= s + 1e-12).count();
        let lo = if seg == 0 { 0.0 } else { self.cuts[seg - 1] };
        let hi = self.cuts.get(seg).copied().unwrap_or(1.0);
        let len = (hi - lo).max(1e-12);
        (
            SegmentPosition {
                segment: seg,
                proportion: ((s - lo) / len).clamp(0.0, 1.0),
            },
            len,
        )
    }
    fn last_segment(&self) -> (usize, f64, f64) {
        let lo = self.cuts.last().copied().unwrap_or(0.0);
        (self.cuts.len(), lo, 1.0 - lo)
    }
    fn at(&self, id: usize) -> f64 {
        self.pos[&id]
    }
}

fn curve_params(c: Option<Curve>) -> (f64, Direction) {
    match c {
        None => (0.0, Direction::MinAngle),
        Some(c) => {
            let mag = match c.sharpness {
                Sharpness::Widely => 0.5,
                Sharpness::Normally => 0.3,
                Sharpness::Sharply => 0.15,
            };
            match c.side {
                Side::Left => (mag, Direction::Counterclockwise),
                Side::Right => (-mag, Direction::Clockwise),
            }
        }
    }
}

fn round(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0 + 0.0
}

fn grasp(p: SegmentPosition) -> Command {
    Command::Grasp(SegmentPosition {
        segment: p.segment,
        proportion: round(p.proportion),
    })
}

#[allow(clippy::too_many_arguments)]
fn mv(r: SegmentPosition, dist: f64, theta: f64, phi: f64, exc: f64, dir: Direction) -> Command {
    Command::Move {
        reference: SegmentPosition {
            segment: r.segment,
            proportion: round(r.proportion),
        },
        distance: round(dist),
        theta_deg: theta,
        phi_deg: phi,
        excursion: round(exc),
        direction: dir,
    }
}

/// Compiles a segment-level program (already parsed) to parametric commands.
pub fn compile(p: &SegProgram, path: &str, source: &str) -> Result<Compiled, Diagnostics> {
    let (final_knot, steps, gauss_after, mut intents) = pass1(p, path, source)?;
    // Pass 2: equal final segment lengths on a unit rope.
    let n = final_knot.passages.len();
    let unit = 1.0 / (n + 1) as f64;
    let pos: BTreeMap<usize, f64> = final_knot
        .passages
        .iter()
        .enumerate()
        .map(|(k, p)| (p.id, (k + 1) as f64 * unit))
        .collect();
    let mut tail = 1.0;
    for (intent, step) in intents.iter_mut().zip(&steps) {
        if let Step::Cross(c) = step {
            tail = 1.0 - pos[&c.on_end];
        }
        intent.tail_after = tail;
    }
    let mut statements = Vec::new();
    let mut text = String::new();
    let emit =
        |line: usize, cmds: Vec<Command>, text: &mut String, statements: &mut Vec<Statement>| {
            for c in cmds {
                text.push_str(&format!("{c}\n"));
                statements.push(Statement { command: c, line });
            }
        };
    for step in &steps {
        match step {
            Step::Cross(c) => {
                text.push_str(&format!("# line {}: {}\n", c.line, c.text));
                let now = Moment::new(&c.before, &pos);
                let (last, last_lo, last_len) = now.last_segment();
                let s_end = now.at(c.on_end);
                let s_x = now.at(c.on_x);
                // Hold half a final segment beyond the end's coming crossing.
                let s_hold = (s_end + 0.5 * unit).min(1.0);
                let hold = SegmentPosition {
                    segment: last,
                    proportion: (s_hold - last_lo) / last_len,
                };
                let (xref, xlen) = now.locate(s_x);
                let far = if c.from == Side::Left { -90.0 } else { 90.0 };
                let near = -far;
                let (exc, dir) = curve_params(c.curving);
                match c.layer {
                    // The paper's one move across works only when the end already lies on the
                    // `from` side; bringing it there first makes the path cross X wherever the
                    // end started.
                    Layer::Over => emit(
                        c.line,
                        vec![
                            Command::Create,
                            grasp(hold),
                            mv(xref, 0.5 * unit / xlen, near, far, 0.0, Direction::MinAngle),
                            mv(xref, 0.5 * unit / xlen, far, far, exc, dir),
                            Command::Drop,
                        ],
                        &mut text,
                        &mut statements,
                    ),
                    Layer::Under => {
                        // 1. Bring the end near the segment, on the `from` side, pointing at it.
                        // 2. Lift the segment over the end. 3. Pull the end under, across.
                        let mut with_crossing = c.before.clone();
                        with_crossing.push(c.on_x);
                        with_crossing.push(c.on_end);
                        let after = Moment::new(&with_crossing, &pos);
                        let (tail, tail_lo, tail_len) = after.last_segment();
                        let (xref_after, xlen_after) = after.locate(s_x);
                        let tip_hold = SegmentPosition {
                            segment: tail,
                            proportion: (s_hold - tail_lo) / tail_len,
                        };
                        emit(
                            c.line,
                            vec![
                                Command::Create,
                                grasp(hold),
                                mv(xref, 0.5 * unit / xlen, near, far, exc, dir),
                                Command::Drop,
                                Command::Create,
                                grasp(xref),
                                mv(xref, unit / xlen, near, 0.0, 0.0, Direction::MinAngle),
                                Command::Drop,
                                Command::Create,
                                grasp(tip_hold),
                                mv(
                                    xref_after,
                                    unit / xlen_after,
                                    far,
                                    far,
                                    0.0,
                                    Direction::MinAngle,
                                ),
                                Command::Drop,
                            ],
                            &mut text,
                            &mut statements,
                        );
                    }
                }
            }
            Step::Extend {
                line,
                text: t,
                amount,
                curving,
                before,
            } => {
                text.push_str(&format!("# line {line}: {t}\n"));
                let now = Moment::new(before, &pos);
                let (last, _, _) = now.last_segment();
                let dist = match amount {
                    Amount::ALittle => 0.25,
                    Amount::Normal => 0.5,
                    Amount::ALot => 1.0,
                };
                let (theta, phi) = match curving {
                    None => (0.0, 0.0),
                    Some(c) => {
                        let (t, f) = match c.sharpness {
                            Sharpness::Widely => (15.0, 45.0),
                            Sharpness::Normally => (30.0, 90.0),
                            Sharpness::Sharply => (60.0, 135.0),
                        };
                        if c.side == Side::Left {
                            (t, f)
                        } else {
                            (-t, -f)
                        }
                    }
                };
                let (exc, dir) = curve_params(*curving);
                let tip = SegmentPosition {
                    segment: last,
                    proportion: 1.0,
                };
                emit(
                    *line,
                    vec![
                        Command::Create,
                        grasp(SegmentPosition {
                            segment: last,
                            proportion: 0.9,
                        }),
                        mv(tip, dist, theta, phi, exc * 0.5, dir),
                        Command::Drop,
                    ],
                    &mut text,
                    &mut statements,
                );
            }
        }
    }
    statements.push(Statement {
        command: Command::Create,
        line: steps.last().map_or(1, |s| match s {
            Step::Cross(c) => c.line,
            Step::Extend { line, .. } => *line,
        }),
    });
    text.push_str("# look at the result\ncreate\n");
    Ok(Compiled {
        program: Program {
            statements,
            warnings: Vec::new(),
        },
        text,
        final_gauss_code: final_knot.gauss_code(),
        gauss_after,
        statements: intents,
    })
}

/// Parses and compiles segment-level text.
pub fn compile_text(source: &str, path: &str) -> Result<Compiled, Diagnostics> {
    let p = super::segment::parse_seg(source, path)?;
    compile(&p, path, source)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::parametric::parse;

    const FIGURE7: &str = "cross over rope from left curving left splitting loop standing
cross under standing from right curving right
cross over loop from right
cross under loop from left
";

    #[test]
    fn figure7_compiles_to_an_alternating_four_crossing_rope() {
        let c = compile_text(FIGURE7, "f7.seg").unwrap();
        assert_eq!(c.final_gauss_code, "O1+ U2+ O3- U4- O2+ U1+ O4- U3-");
        let after: Vec<&str> = c.gauss_after.iter().map(|(_, g)| g.as_str()).collect();
        assert_eq!(
            after,
            vec![
                "U1+ O1+",
                "O1+ U2+ O2+ U1+",
                "O1+ U2+ U3- O2+ U1+ O3-",
                "O1+ U2+ O3- U4- O2+ U1+ O4- U3-"
            ]
        );
        // The interpreter's view: each statement's target segment, numbered as the rope is then.
        let targets: Vec<usize> = c
            .statements
            .iter()
            .map(|s| match s.action {
                IntentAction::Cross { target, .. } => target,
                IntentAction::Extend { .. } => usize::MAX,
            })
            .collect();
        assert_eq!(targets, vec![0, 0, 2, 2]);
        assert_eq!(c.statements[1].gauss_before, "U1+ O1+");
        assert_eq!(c.statements[3].gauss_after, c.final_gauss_code);
        let tails: Vec<f64> = c.statements.iter().map(|s| s.tail_after).collect();
        assert!(tails.windows(2).all(|w| w[1] < w[0]), "{tails:?}");
        // 2 cross overs × 5 commands, 2 cross unders × 12, and a final create.
        assert_eq!(c.program.statements.len(), 35);
        // The compiled text is a valid parametric program.
        let reparsed = parse(&c.text, "out.knot").unwrap();
        assert_eq!(reparsed.statements.len(), 35);
    }

    #[test]
    fn first_cross_over_grasps_the_end_and_crosses_the_middle_of_the_rope() {
        let c = compile_text("cross over rope from left\n", "x.seg").unwrap();
        let cmds: Vec<String> = c.program.commands().map(|c| c.to_string()).collect();
        // Final knot: 2 passages, 3 equal segments of 1/3. The crossing on the rope is at 1/3,
        // the end's at 2/3; hold at 2/3 + 1/6 = 5/6 of the (single) segment.
        assert_eq!(
            cmds,
            vec![
                "create",
                "grasp 0 .833",
                "move 0 .333 .167 90 -90 0 min-angle",
                "move 0 .333 .167 -90 -90 0 min-angle",
                "drop",
                "create",
            ]
        );
        assert_eq!(c.final_gauss_code, "U1+ O1+");
    }

    #[test]
    fn segment_numbers_follow_the_abstract_knot() {
        // After the first cross (3 segments), crossing `standing` (segment 0) grasps segment 2.
        let c = compile_text(
            "cross over rope from left splitting loop standing\ncross over standing from right\n",
            "x",
        )
        .unwrap();
        let cmds: Vec<String> = c.program.commands().map(|c| c.to_string()).collect();
        assert!(cmds[6].starts_with("grasp 2 "), "{cmds:?}");
        assert!(cmds[7].starts_with("move 0 "), "{cmds:?}");
        assert_eq!(c.final_gauss_code, "U1- U2+ O2+ O1-");
    }

    #[test]
    fn unknown_names_are_errors_listing_the_names() {
        let e = compile_text(
            "cross over rope from left\ncross over loop from left\n",
            "n.seg",
        )
        .unwrap_err();
        let s = e.to_string();
        assert!(
            s.contains("n.seg:2:12: error: no segment is named `loop`; the names so far are rope"),
            "{s}"
        );
    }
}
