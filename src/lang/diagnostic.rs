//! Compiler-style diagnostics: `path:line:col: error: message` (or `warning:`), then the source line and a
//! caret under the offending text. Hand-written because the well-known crates (codespan,
//! ariadne, miette, annotate-snippets) each put the location on a line of its own, and the
//! one-line GCC form is what editors and `grep` jump to.

use std::fmt;

/// Whether a diagnostic stops the program (error) or only flags something odd (warning).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

impl Severity {
    pub fn word(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// One problem in a source file, located by 1-based line and column (in characters).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub line: usize,
    pub column: usize,
    /// How many characters to underline (at least 1).
    pub width: usize,
    pub message: String,
    /// The whole source line, for the snippet.
    pub source_line: String,
}

impl Diagnostic {
    /// Renders with the file name: the first line is `path:line:col: error: message`.
    pub fn render(&self, path: &str) -> String {
        let gutter = self.line.to_string().len();
        let pad: String = self
            .source_line
            .chars()
            .take(self.column.saturating_sub(1))
            .map(|c| if c == '\t' { '\t' } else { ' ' })
            .collect();
        format!(
            "{path}:{}:{}: {}: {}\n {:>gutter$} | {}\n {:>gutter$} | {}{}",
            self.line,
            self.column,
            self.severity.word(),
            self.message,
            self.line,
            self.source_line,
            "",
            pad,
            "^".repeat(self.width.max(1)),
        )
    }
}

/// All diagnostics of one file, rendered together.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostics {
    pub path: String,
    pub items: Vec<Diagnostic>,
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.items.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{}", d.render(&self.path))?;
        }
        let n = self
            .items
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count();
        write!(
            f,
            "\n{}: {n} error{}",
            self.path,
            if n == 1 { "" } else { "s" }
        )
    }
}

impl std::error::Error for Diagnostics {}

/// Where a JSON file went wrong: 1-based line and column and serde's message without its
/// trailing " at line L column C", so callers can print `path:line:col: error: message`.
pub fn json_error_parts(e: &serde_json::Error) -> (usize, usize, String) {
    let message = e.to_string();
    let message = message.split(" at line").next().unwrap_or("").to_string();
    (e.line(), e.column(), message)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_location_snippet_and_caret() {
        let d = Diagnostic {
            severity: Severity::Error,
            line: 3,
            column: 9,
            width: 3,
            message: "proportion 1.5 is outside 0 to 1".into(),
            source_line: "grasp 0 1.5".into(),
        };
        assert_eq!(
            d.render("a.knot"),
            "a.knot:3:9: error: proportion 1.5 is outside 0 to 1\n 3 | grasp 0 1.5\n   |         ^^^"
        );
    }
}
