//! Diagnostics shown inline in the program editor: the characters a diagnostic points at are
//! underlined and tinted in the text itself (red for errors, amber for warnings), as the
//! message below the editor gives their line:column.

use crate::lang::Severity;
use crate::lang::diagnostic::Diagnostic;
use egui::text::{LayoutJob, TextFormat};
use egui::{Color32, FontId, Stroke};
use std::ops::Range;

/// The text cut into runs: byte range and the worst severity pointing at it (`None`: plain).
pub fn marked_runs(
    text: &str,
    diagnostics: &[Diagnostic],
) -> Vec<(Range<usize>, Option<Severity>)> {
    // Byte offset where each line starts (1-based lines in the diagnostics).
    let line_starts: Vec<usize> = std::iter::once(0)
        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
        .collect();
    let mut mark: Vec<Option<Severity>> = vec![None; text.len()];
    for d in diagnostics {
        let Some(&start) = d.line.checked_sub(1).and_then(|l| line_starts.get(l)) else {
            continue;
        };
        let line = text[start..].split('\n').next().unwrap_or("");
        let chars: Vec<(usize, char)> = line.char_indices().collect();
        if chars.is_empty() {
            continue;
        }
        // Columns are 1-based characters; a column past the end marks the last character.
        let first = d.column.saturating_sub(1).min(chars.len() - 1);
        let last = (first + d.width.max(1)).min(chars.len());
        for &(off, c) in &chars[first..last] {
            for m in &mut mark[start + off..start + off + c.len_utf8()] {
                if *m != Some(Severity::Error) {
                    *m = Some(d.severity);
                }
            }
        }
    }
    let mut runs: Vec<(Range<usize>, Option<Severity>)> = Vec::new();
    for (i, m) in mark.into_iter().enumerate() {
        match runs.last_mut() {
            Some((r, prev)) if *prev == m => r.end = i + 1,
            _ => runs.push((i..i + 1, m)),
        }
    }
    runs
}

/// The editor's layout: monospace text with the diagnosed characters marked.
pub fn program_layout(
    text: &str,
    diagnostics: &[Diagnostic],
    font: FontId,
    colour: Color32,
    wrap_width: f32,
) -> LayoutJob {
    let mut job = LayoutJob::default();
    for (range, severity) in marked_runs(text, diagnostics) {
        let mut format = TextFormat::simple(font.clone(), colour);
        if let Some(s) = severity {
            let c = match s {
                Severity::Error => Color32::from_rgb(255, 90, 90),
                _ => Color32::from_rgb(240, 200, 80),
            };
            format.color = c;
            format.background = c.gamma_multiply(0.25);
            format.underline = Stroke::new(1.5, c);
        }
        job.append(&text[range], 0.0, format);
    }
    job.wrap.max_width = wrap_width;
    job
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::parametric::parse;

    #[test]
    fn the_diagnosed_token_is_marked_and_nothing_else() {
        let text = "create\ngrasp 0 .95\nmove 0 .5 .1 90 zz .3 clockwise\ndrop\n";
        let diags = parse(text, "p.knot").unwrap_err();
        let runs = marked_runs(text, &diags.items);
        let marked: Vec<&str> = runs
            .iter()
            .filter(|(_, s)| *s == Some(Severity::Error))
            .map(|(r, _)| &text[r.clone()])
            .collect();
        assert_eq!(marked, vec!["zz"]);
        let whole: String = runs.iter().map(|(r, _)| &text[r.clone()]).collect();
        assert_eq!(whole, text, "the runs cover the text exactly");
    }

    #[test]
    fn odd_positions_never_panic() {
        let d = |line, column, width| Diagnostic {
            severity: Severity::Warning,
            line,
            column,
            width,
            message: String::new(),
            source_line: String::new(),
        };
        let text = "é\n\nab";
        for diag in [d(0, 0, 0), d(2, 5, 3), d(3, 9, 9), d(9, 1, 1), d(1, 1, 4)] {
            let runs = marked_runs(text, &[diag]);
            let whole: String = runs.iter().map(|(r, _)| &text[r.clone()]).collect();
            assert_eq!(whole, text);
        }
        assert_eq!(
            marked_runs(text, &[d(3, 9, 9)]).last().unwrap().1,
            Some(Severity::Warning)
        );
    }
}
