//! Places in a text, for error messages: the line and column of a byte offset, the caret line
//! under an offending span, and text shown on one line. Every message of kinsym that points
//! into its input (the expression parser, the robot spec and URDF loaders, `emit`'s solver
//! specs, the `--on` relation of `kinsym poles`, the CLI's one-line errors) goes through here.
//!
//! Offsets are byte offsets into the text, as parsers report them; one past the end, or inside
//! a multi-byte character, is moved back to the character it falls in, so no offset panics.
//! Lines end at `\n`, and a `\r` before it (CRLF) is part of the line ending, not of the line.
//! Columns count characters, not bytes: `θ = 1` has `=` at column 3.

use std::fmt;
use std::ops::Range;

/// The 1-based line and column (counted in characters) of byte offset `at` of `text`.
///
/// ```
/// use kinsym::diagnostic::line_column;
/// assert_eq!(line_column("a = 1\nθ = 2\n", 9), (2, 3)); // the `=` after the two-byte θ
/// ```
pub fn line_column(text: &str, at: usize) -> (usize, usize) {
    let at = floor_char_boundary(text, at);
    let before = text.get(..at).unwrap_or("");
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before.get(line_start..).map_or(0, |s| s.chars().count()) + 1)
}

/// The line of `text` that holds `span.start` and, below it, carets under the characters of
/// `span` (those on that line; at least one, so that an empty span or one at the end of the
/// text still shows where), both indented by two spaces. Control characters of the line are
/// shown as spaces, so that the carets stay aligned under a tab.
///
/// ```
/// use kinsym::diagnostic::caret;
/// assert_eq!(caret("2 * sinh(q1)", 4..8), "  2 * sinh(q1)\n      ^^^^");
/// ```
pub fn caret(text: &str, span: Range<usize>) -> String {
    let start = floor_char_boundary(text, span.start);
    let (line_start, line_end) = line_bounds(text, start);
    let start = start.min(line_end);
    let end = floor_char_boundary(text, span.end).clamp(start, line_end);
    let chars = |range: Range<usize>| text.get(range).unwrap_or("").chars();
    let line: String =
        chars(line_start..line_end).map(|c| if c.is_control() { ' ' } else { c }).collect();
    let pad = chars(line_start..start).count();
    let width = chars(start..end).count().max(1);
    format!("  {line}\n  {}{}", " ".repeat(pad), "^".repeat(width))
}

/// Whether `message` ends in a caret line as [`caret`] writes it: such a message is meant to
/// be read on several lines, its last one under the line before.
pub fn ends_with_caret(message: &str) -> bool {
    message.contains('\n')
        && message.lines().last().is_some_and(|l| {
            let l = l.trim();
            !l.is_empty() && l.chars().all(|c| c == '^')
        })
}

/// Text from a file or the command line shown on one line: line breaks and other control
/// characters as escapes (`\n`, `\t`, `\u{7}`), so that a message stays the single line it
/// promises whatever the text it quotes.
///
/// ```
/// use kinsym::diagnostic::OneLine;
/// assert_eq!(OneLine("a\nb\tc").to_string(), "a\\nb\\tc");
/// ```
#[derive(Clone, Copy, Debug)]
pub struct OneLine<'a>(pub &'a str);

impl fmt::Display for OneLine<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in self.0.chars() {
            if c.is_control() {
                write!(f, "{}", c.escape_debug())?;
            } else {
                write!(f, "{c}")?;
            }
        }
        Ok(())
    }
}

/// The largest char boundary of `text` at or before `at` (the end of `text` past it).
fn floor_char_boundary(text: &str, at: usize) -> usize {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

/// The byte range of the line of `text` that holds the char boundary `at`, without its line
/// ending (`\n` or `\r\n`).
fn line_bounds(text: &str, at: usize) -> (usize, usize) {
    let start = text.get(..at).and_then(|s| s.rfind('\n')).map_or(0, |i| i + 1);
    let end = text.get(at..).and_then(|s| s.find('\n')).map_or(text.len(), |i| at + i);
    let crlf = end < text.len() && text.get(start..end).is_some_and(|l| l.ends_with('\r'));
    (start, if crlf { end - 1 } else { end })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_columns_count_characters() {
        let text = "a = 1\nθ = \"x\"\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        // 'θ' takes two bytes, so byte 10 is the fourth character of line 2.
        assert_eq!(line_column(text, 10), (2, 4));
        // Inside θ (byte 7): the character it belongs to.
        assert_eq!(line_column(text, 7), (2, 1));
        // At and past the end: the empty line after the last newline.
        assert_eq!(line_column(text, text.len()), (3, 1));
        assert_eq!(line_column(text, 999), (3, 1));
        assert_eq!(line_column("", 5), (1, 1));
    }

    #[test]
    fn crlf_lines_count_like_lf_lines() {
        let (lf, crlf) = ("ab\ncd\n", "ab\r\ncd\r\n");
        // 'd' is byte 4 of the LF text and byte 5 of the CRLF one: line 2, column 2 in both.
        assert_eq!(line_column(lf, 4), (2, 2));
        assert_eq!(line_column(crlf, 5), (2, 2));
        // The caret rendering of a CRLF line shows no trailing '\r' (as a space or otherwise).
        assert_eq!(caret(crlf, 4..6), "  cd\n  ^^");
        assert_eq!(caret(crlf, 4..6), caret(lf, 3..5));
        // A span over the line ending stops at the end of the line's text.
        assert_eq!(caret(crlf, 1..4), "  ab\n   ^");
    }

    #[test]
    fn carets_sit_under_the_characters_of_the_span() {
        // Multi-byte characters before and inside the span: one caret per character.
        let text = "θ + sin(αβ)";
        let start = text.find('α').unwrap();
        let end = text.find(')').unwrap();
        assert_eq!(caret(text, start..end), "  θ + sin(αβ)\n          ^^");
        // An empty span marks one character; at the end of the text, the place after it.
        assert_eq!(caret("q1 +", 4..4), "  q1 +\n      ^");
        assert_eq!(caret("q1 +", 1..1), "  q1 +\n   ^");
        // Offsets past the end or inside a character are moved back, never a panic.
        assert_eq!(caret("q1", 7..9), "  q1\n    ^");
        assert_eq!(caret(text, 1..2), "  θ + sin(αβ)\n  ^");
        // Only the line of the span's start is shown; control characters become spaces.
        assert_eq!(caret("a\nb\tc + d\ne", 6..9), "  b c + d\n      ^^^");
        assert_eq!(caret("", 0..0), "  \n  ^");
    }

    #[test]
    fn caret_messages_are_recognised() {
        let rendered = format!("unexpected end at column 5\n{}", caret("q1 +", 4..4));
        assert!(ends_with_caret(&rendered));
        assert!(!ends_with_caret("^^^"), "one line is no rendering");
        assert!(!ends_with_caret("a\nb"));
        assert!(!ends_with_caret("a\n  "));
    }

    #[test]
    fn one_line_escapes_control_characters() {
        assert_eq!(OneLine("a\r\tb\u{7}").to_string(), "a\\r\\tb\\u{7}");
        assert_eq!(OneLine("θ = 'x'").to_string(), "θ = 'x'");
        assert!(!OneLine("a\nb").to_string().contains('\n'));
    }
}
