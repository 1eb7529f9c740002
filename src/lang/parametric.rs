//! The parametric knot language of paper §4.1: `grasp`, `move`, `drop`, `create`.
//!
//! ```text
//! grasp <segment> <proportion>
//! move  <segment> <proportion> <distance> <theta> <phi> <excursion> <direction>
//! drop
//! create
//! ```
//! One command a line; `#` starts a comment; blank lines and CRLF line ends are fine.
//! Segments count from 0 at the standing end; a proportion is a fraction of the segment's
//! length (0 at its standing-end side); distance is in units of the reference segment's
//! length; θ and φ are degrees counterclockwise from the rope's orientation at the reference
//! point; direction is `clockwise`, `counterclockwise` or `min-angle`.
//!
//! The parser reports every error in the file at once, each with line and column, and never
//! panics. The printer writes canonical text (numbers in their shortest exact form, without a
//! leading zero as the paper writes them: `.95`, `-.05`), so `print(parse(print(p))) ==
//! print(p)`.

use super::diagnostic::{Diagnostic, Diagnostics, Severity};
use std::fmt;

/// How the held rope's orientation turns from φ0 to φ1 during a move (paper §4.1.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    Clockwise,
    Counterclockwise,
    MinAngle,
}

impl Direction {
    pub const ALL: [Direction; 3] = [
        Direction::Clockwise,
        Direction::Counterclockwise,
        Direction::MinAngle,
    ];

    pub fn keyword(self) -> &'static str {
        match self {
            Direction::Clockwise => "clockwise",
            Direction::Counterclockwise => "counterclockwise",
            Direction::MinAngle => "min-angle",
        }
    }

    pub fn from_keyword(word: &str) -> Option<Direction> {
        Direction::ALL.into_iter().find(|d| d.keyword() == word)
    }
}

/// A point on the rope: a segment and a fraction of its length (paper §4.1.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentPosition {
    pub segment: usize,
    pub proportion: f64,
}

/// One parametric command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Grasp the rope at a segment position.
    Grasp(SegmentPosition),
    /// Move the held rope to a frame relative to `reference`, along a path.
    Move {
        reference: SegmentPosition,
        /// In units of the reference segment's length. The paper's Figure 3 writes negative
        /// distances; a negative one points the opposite way (θ + 180°).
        distance: f64,
        /// Direction of the destination from the reference point, degrees counterclockwise
        /// from the rope's orientation there.
        theta_deg: f64,
        /// Goal orientation of the held rope, degrees counterclockwise from the rope's
        /// orientation at the reference point.
        phi_deg: f64,
        /// Signed deviation of the via point from the straight path, in units of |P0P1|.
        excursion: f64,
        direction: Direction,
    },
    /// Release the rope where it is.
    Drop,
    /// Take a new image and rebuild the knot graph.
    Create,
}

impl Command {
    pub fn keyword(&self) -> &'static str {
        match self {
            Command::Grasp(_) => "grasp",
            Command::Move { .. } => "move",
            Command::Drop => "drop",
            Command::Create => "create",
        }
    }

    /// The segment positions the command refers to.
    pub fn segment_position(&self) -> Option<SegmentPosition> {
        match self {
            Command::Grasp(p) => Some(*p),
            Command::Move { reference, .. } => Some(*reference),
            _ => None,
        }
    }

    /// The same command with its numbers rounded to what a person writes: proportions,
    /// distances and excursions to 3 decimals, angles to 0.1°. The editor shows and runs the
    /// rounded command, so what is printed is exactly what is executed.
    pub fn rounded(&self) -> Command {
        let r3 = |x: f64| (x * 1000.0).round() / 1000.0 + 0.0;
        let r1 = |x: f64| (x * 10.0).round() / 10.0 + 0.0;
        match *self {
            Command::Grasp(p) => Command::Grasp(SegmentPosition {
                segment: p.segment,
                proportion: r3(p.proportion),
            }),
            Command::Move {
                reference,
                distance,
                theta_deg,
                phi_deg,
                excursion,
                direction,
            } => Command::Move {
                reference: SegmentPosition {
                    segment: reference.segment,
                    proportion: r3(reference.proportion),
                },
                distance: r3(distance),
                theta_deg: r1(theta_deg),
                phi_deg: r1(phi_deg),
                excursion: r3(excursion),
                direction,
            },
            c => c,
        }
    }
}

/// Formats a number canonically: shortest exact form, no leading zero (`.95`, `-.05`, `0`).
pub fn format_number(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x }; // no "-0"
    let s = format!("{x}");
    if let Some(rest) = s.strip_prefix("0.") {
        format!(".{rest}")
    } else if let Some(rest) = s.strip_prefix("-0.") {
        format!("-.{rest}")
    } else {
        s
    }
}

impl fmt::Display for Command {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Command::Grasp(p) => {
                write!(f, "grasp {} {}", p.segment, format_number(p.proportion))
            }
            Command::Move {
                reference,
                distance,
                theta_deg,
                phi_deg,
                excursion,
                direction,
            } => {
                write!(
                    f,
                    "move {} {} {} {} {} {} {}",
                    reference.segment,
                    format_number(reference.proportion),
                    format_number(*distance),
                    format_number(*theta_deg),
                    format_number(*phi_deg),
                    format_number(*excursion),
                    direction.keyword()
                )
            }
            Command::Drop => write!(f, "drop"),
            Command::Create => write!(f, "create"),
        }
    }
}

/// A command with where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Statement {
    pub command: Command,
    /// 1-based source line.
    pub line: usize,
}

/// A parsed program.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Program {
    pub statements: Vec<Statement>,
    /// Things that parse but look unintended (e.g. a negative distance).
    pub warnings: Vec<Diagnostic>,
}

impl Program {
    pub fn commands(&self) -> impl Iterator<Item = &Command> {
        self.statements.iter().map(|s| &s.command)
    }

    /// Builds a program from commands, numbering them as lines 1, 2, ….
    pub fn from_commands(commands: impl IntoIterator<Item = Command>) -> Program {
        Program {
            statements: commands
                .into_iter()
                .enumerate()
                .map(|(i, command)| Statement {
                    command,
                    line: i + 1,
                })
                .collect(),
            warnings: Vec::new(),
        }
    }

    /// Canonical text: one command a line, `\n` line ends, a final newline.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        for st in &self.statements {
            s.push_str(&st.command.to_string());
            s.push('\n');
        }
        s
    }
}

/// A whitespace-separated word with its 1-based column.
struct Token<'a> {
    text: &'a str,
    column: usize,
}

fn tokens(line: &str) -> Vec<Token<'_>> {
    let mut out = Vec::new();
    let mut start: Option<(usize, usize)> = None; // (byte, column)
    let mut column = 0;
    for (byte, ch) in line.char_indices() {
        column += 1;
        if ch.is_whitespace() {
            if let Some((b, c)) = start.take() {
                out.push(Token {
                    text: &line[b..byte],
                    column: c,
                });
            }
        } else if start.is_none() {
            start = Some((byte, column));
        }
    }
    if let Some((b, c)) = start {
        out.push(Token {
            text: &line[b..],
            column: c,
        });
    }
    out
}

/// Parses program text; `path` names the source in diagnostics. Errors come back all at
/// once (with any warnings); warnings alone ride along in `Program::warnings`.
pub fn parse(text: &str, path: &str) -> Result<Program, Diagnostics> {
    let mut statements = Vec::new();
    let mut items = Vec::new();
    for (i, raw) in text.split('\n').enumerate() {
        let line_no = i + 1;
        let full = raw.strip_suffix('\r').unwrap_or(raw);
        let code = match full.find('#') {
            Some(k) => &full[..k],
            None => full,
        };
        let toks = tokens(code);
        if toks.is_empty() {
            continue;
        }
        let mut errs = Vec::new();
        let mut err = |column: usize, width: usize, message: String| {
            let severity = if message.starts_with("negative") {
                Severity::Warning
            } else {
                Severity::Error
            };
            errs.push(Diagnostic {
                severity,
                line: line_no,
                column,
                width,
                message,
                source_line: full.to_string(),
            });
        };
        let end_col = code.chars().count() + 1;
        let cmd = parse_command(&toks, end_col, &mut err);
        items.extend(errs);
        if let Some(command) = cmd {
            statements.push(Statement {
                command,
                line: line_no,
            });
        }
    }
    let (warnings, errors): (Vec<_>, Vec<_>) = items
        .into_iter()
        .partition(|d| d.severity == Severity::Warning);
    if errors.is_empty() {
        Ok(Program {
            statements,
            warnings,
        })
    } else {
        let mut items = errors;
        items.extend(warnings);
        items.sort_by_key(|d| (d.line, d.column));
        Err(Diagnostics {
            path: path.to_string(),
            items,
        })
    }
}

const USAGE_GRASP: &str = "grasp <segment> <proportion>";
const USAGE_MOVE: &str =
    "move <segment> <proportion> <distance> <theta> <phi> <excursion> <direction>";

fn parse_command(
    toks: &[Token<'_>],
    end_col: usize,
    err: &mut impl FnMut(usize, usize, String),
) -> Option<Command> {
    let head = &toks[0];
    let args = &toks[1..];
    let width = |t: &Token<'_>| t.text.chars().count();
    let arity = |want: usize, usage: &str, err: &mut dyn FnMut(usize, usize, String)| -> bool {
        if args.len() < want {
            err(
                end_col,
                1,
                format!(
                    "`{}` needs {want} argument{}, found {}; write `{usage}`",
                    head.text,
                    if want == 1 { "" } else { "s" },
                    args.len()
                ),
            );
            false
        } else if args.len() > want {
            let extra = &args[want];
            err(
                extra.column,
                width(extra),
                format!(
                    "unexpected `{}` after `{}`; write `{usage}`",
                    extra.text, head.text
                ),
            );
            false
        } else {
            true
        }
    };
    match head.text {
        "grasp" => {
            if !arity(2, USAGE_GRASP, err) {
                return None;
            }
            let pos = segment_position(&args[0], &args[1], err)?;
            Some(Command::Grasp(pos))
        }
        "move" => {
            if !arity(7, USAGE_MOVE, err) {
                return None;
            }
            let reference = segment_position(&args[0], &args[1], err);
            // The paper assumes distance ≥ 0 yet its own Figure 3 writes `-.05` and `-.28`; we
            // read a negative distance as the polar convention does (|d| at θ + 180°) and warn.
            let distance = number(&args[2], "distance", err).inspect(|d| {
                if *d < 0.0 {
                    err(
                        args[2].column,
                        width(&args[2]),
                        format!(
                            "negative distance {}: read as {} at theta + 180°",
                            args[2].text,
                            format_number(-d)
                        ),
                    );
                }
            });
            let theta = angle(&args[3], "theta", err);
            let phi = angle(&args[4], "phi", err);
            let excursion = number(&args[5], "excursion", err);
            let direction = Direction::from_keyword(args[6].text);
            if direction.is_none() {
                err(
                    args[6].column,
                    width(&args[6]),
                    format!(
                        "unknown direction `{}`; use clockwise, counterclockwise or min-angle",
                        args[6].text
                    ),
                );
            }
            Some(Command::Move {
                reference: reference?,
                distance: distance?,
                theta_deg: theta?,
                phi_deg: phi?,
                excursion: excursion?,
                direction: direction?,
            })
        }
        "drop" => arity(0, "drop", err).then_some(Command::Drop),
        "create" => arity(0, "create", err).then_some(Command::Create),
        other => {
            let hint = ["grasp", "move", "drop", "create"]
                .into_iter()
                .find(|k| edit_distance(k, &other.to_lowercase()) <= 2)
                .map(|k| format!("did you mean `{k}`? "))
                .unwrap_or_default();
            err(
                head.column,
                width(head),
                format!(
                    "unknown command `{other}`; {hint}the commands are grasp, move, drop, create"
                ),
            );
            None
        }
    }
}

fn segment_position(
    seg: &Token<'_>,
    prop: &Token<'_>,
    err: &mut impl FnMut(usize, usize, String),
) -> Option<SegmentPosition> {
    let segment = if !seg.text.is_empty() && seg.text.bytes().all(|b| b.is_ascii_digit()) {
        match seg.text.parse::<usize>() {
            Ok(n) => Some(n),
            Err(_) => {
                err(
                    seg.column,
                    seg.text.chars().count(),
                    format!("segment number {} is too large", seg.text),
                );
                None
            }
        }
    } else {
        err(
            seg.column,
            seg.text.chars().count(),
            format!(
                "segment `{}` must be a whole number ≥ 0 (segments count from 0 at the standing end)",
                seg.text
            ),
        );
        None
    };
    let proportion = number(prop, "proportion", err).and_then(|p| {
        if (0.0..=1.0).contains(&p) {
            Some(p)
        } else {
            err(
                prop.column,
                prop.text.chars().count(),
                format!(
                    "proportion {} is outside 0 to 1 (a fraction of the segment's length)",
                    prop.text
                ),
            );
            None
        }
    });
    Some(SegmentPosition {
        segment: segment?,
        proportion: proportion?,
    })
}

fn number(t: &Token<'_>, what: &str, err: &mut impl FnMut(usize, usize, String)) -> Option<f64> {
    let looks_numeric = t
        .text
        .bytes()
        .all(|b| b.is_ascii_digit() || b"+-.eE".contains(&b))
        && t.text.bytes().any(|b| b.is_ascii_digit());
    match t.text.parse::<f64>() {
        Ok(v) if looks_numeric && v.is_finite() => Some(v),
        _ => {
            err(
                t.column,
                t.text.chars().count(),
                format!("{what} `{}` is not a number", t.text),
            );
            None
        }
    }
}

fn angle(t: &Token<'_>, what: &str, err: &mut impl FnMut(usize, usize, String)) -> Option<f64> {
    let v = number(t, what, err)?;
    if (-180.0..=180.0).contains(&v) {
        Some(v)
    } else {
        err(
            t.column,
            t.text.chars().count(),
            format!("{what} {} is outside −180 to 180 degrees", t.text),
        );
        None
    }
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    pub(crate) const FIGURE3: &str = "grasp 0 .95
move 0 .35 .10 -135 -90 .25 counterclockwise
move 0 .1 -.05 90 90 .15 clockwise
drop
create
grasp 0 .5
move 0 .5 -.28 90 0 0 min-angle
drop
";

    #[test]
    fn figure3_parses_as_printed() {
        let p = parse(FIGURE3, "fig3.knot").unwrap();
        assert_eq!(p.statements.len(), 8);
        let warned: Vec<(usize, usize)> = p.warnings.iter().map(|w| (w.line, w.column)).collect();
        assert_eq!(warned, vec![(3, 11), (7, 11)]);
        assert!(
            p.warnings[0]
                .render("f")
                .starts_with("f:3:11: warning: negative distance -.05")
        );
        assert_eq!(
            p.statements[1].command,
            Command::Move {
                reference: SegmentPosition {
                    segment: 0,
                    proportion: 0.35
                },
                distance: 0.10,
                theta_deg: -135.0,
                phi_deg: -90.0,
                excursion: 0.25,
                direction: Direction::Counterclockwise,
            }
        );
        assert_eq!(
            p.statements[6].command.to_string(),
            "move 0 .5 -.28 90 0 0 min-angle"
        );
        assert_eq!(
            p.statements[1].command.to_string(),
            "move 0 .35 .1 -135 -90 .25 counterclockwise"
        );
    }

    #[test]
    fn comments_blank_lines_and_crlf() {
        let p = parse("# a program\r\n\r\ngrasp 0 .5  # hold\r\n  drop\r\n", "x").unwrap();
        assert_eq!(p.statements.len(), 2);
        assert_eq!(p.statements[0].line, 3);
        assert_eq!(p.statements[1].line, 4);
    }

    #[test]
    fn every_error_is_reported_with_line_and_column() {
        let text = "grasp 0 1.5\nmove 0 .5 1 200 0 0 sideways\ngrab 1 .5\ndrop now\ngrasp x .5\nmove 0 .5\n";
        let d = parse(text, "bad.knot").unwrap_err();
        let rendered = d.to_string();
        let firsts: Vec<String> = d
            .items
            .iter()
            .map(|i| format!("{}:{} {}", i.line, i.column, i.message))
            .collect();
        assert_eq!(d.items.len(), 7, "{firsts:#?}");
        assert!(
            rendered.starts_with("bad.knot:1:9: error: proportion 1.5 is outside 0 to 1"),
            "{rendered}"
        );
        assert!(
            rendered.contains("bad.knot:2:13: error: theta 200 is outside"),
            "{rendered}"
        );
        assert!(
            rendered.contains("bad.knot:2:21: error: unknown direction `sideways`"),
            "{rendered}"
        );
        assert!(
            rendered.contains("bad.knot:3:1: error: unknown command `grab`; did you mean `grasp`?"),
            "{rendered}"
        );
        assert!(
            rendered.contains("bad.knot:4:6: error: unexpected `now` after `drop`"),
            "{rendered}"
        );
        assert!(
            rendered.contains("bad.knot:5:7: error: segment `x` must be a whole number"),
            "{rendered}"
        );
        assert!(
            rendered.contains("bad.knot:6:10: error: `move` needs 7 arguments, found 2"),
            "{rendered}"
        );
        assert!(
            rendered.contains(" 2 | move 0 .5 1 200 0 0 sideways\n   |             ^^^"),
            "{rendered}"
        );
    }

    #[test]
    fn rejects_non_numbers_that_rust_would_parse() {
        for word in ["inf", "NaN", "infinity", "-inf", "1e999"] {
            assert!(parse(&format!("grasp 0 {word}"), "x").is_err(), "{word}");
        }
    }

    #[test]
    fn canonical_numbers() {
        assert_eq!(format_number(0.95), ".95");
        assert_eq!(format_number(-0.05), "-.05");
        assert_eq!(format_number(-135.0), "-135");
        assert_eq!(format_number(-0.0), "0");
        assert_eq!(format_number(1.0), "1");
    }

    fn arb_command() -> impl Strategy<Value = Command> {
        let pos = (0usize..40, 0.0f64..=1.0).prop_map(|(segment, proportion)| SegmentPosition {
            segment,
            proportion,
        });
        let dir = prop_oneof![
            Just(Direction::Clockwise),
            Just(Direction::Counterclockwise),
            Just(Direction::MinAngle)
        ];
        prop_oneof![
            pos.clone().prop_map(Command::Grasp),
            (
                pos,
                -1.0f64..5.0,
                -180.0f64..=180.0,
                -180.0f64..=180.0,
                -2.0f64..2.0,
                dir
            )
                .prop_map(
                    |(reference, distance, theta_deg, phi_deg, excursion, direction)| {
                        Command::Move {
                            reference,
                            distance,
                            theta_deg,
                            phi_deg,
                            excursion,
                            direction,
                        }
                    }
                ),
            Just(Command::Drop),
            Just(Command::Create),
        ]
    }

    proptest! {
        #[test]
        fn printing_a_parsed_canonical_program_gives_the_same_text(
            cmds in proptest::collection::vec(arb_command(), 0..30)
        ) {
            let text = Program::from_commands(cmds.clone()).to_text();
            let parsed = parse(&text, "gen").unwrap();
            prop_assert_eq!(parsed.to_text(), text.clone());
            prop_assert!(parsed.warnings.iter().all(|w| w.message.starts_with("negative distance")));
            let back: Vec<Command> = parsed.commands().copied().collect();
            prop_assert_eq!(back, cmds);
        }

        #[test]
        fn parser_never_panics(text in "\\PC{0,200}") {
            let _ = parse(&text, "fuzz");
        }

        #[test]
        fn parser_never_panics_on_command_like_text(
            words in proptest::collection::vec(
                prop_oneof![Just("grasp".to_string()), Just("move".to_string()), Just("drop".to_string()),
                            Just("#".to_string()), Just("\r\n".to_string()), "[-+.0-9eE]{1,6}", "[a-z-]{1,8}"],
                0..40)
        ) {
            let _ = parse(&words.join(" "), "fuzz");
        }
    }
}
