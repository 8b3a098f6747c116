//! A tiny document model for the report, rendered both as Markdown and as self-contained HTML.
//!
//! Sections are built once as [`Block`]s; `report.md` references the SVG files written beside
//! it, and `report.html` inlines the same SVGs, so the two never disagree.

use std::fmt::Write as _;

/// One block of a section.
#[derive(Clone, Debug)]
pub enum Block {
    /// A paragraph of inline Markdown (backticks and `**bold**` are understood by the HTML side).
    Para(String),
    /// Preformatted text (formulas in Unicode, tool output).
    Code(String),
    /// A LaTeX display block (`$$ … $$` in Markdown; shown as code in HTML).
    Math(String),
    /// A table: header and rows of cells (inline Markdown).
    Table(Vec<String>, Vec<Vec<String>>),
    /// A figure: file name, caption and the SVG text.
    Figure(String, String, String),
    /// A bulleted list.
    List(Vec<String>),
}

/// A section: a title and its blocks.
#[derive(Clone, Debug)]
pub struct Section {
    /// The heading.
    pub title: String,
    /// The content.
    pub blocks: Vec<Block>,
    /// One line per finding, for the terminal summary (not rendered in the document).
    pub findings: Vec<String>,
}

impl Section {
    /// An empty section.
    pub fn new(title: impl Into<String>) -> Section {
        Section { title: title.into(), blocks: Vec::new(), findings: Vec::new() }
    }

    /// Appends a paragraph.
    pub fn para(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Para(text.into()));
        self
    }

    /// Appends preformatted text.
    pub fn code(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Code(text.into()));
        self
    }

    /// Appends LaTeX.
    pub fn math(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Math(text.into()));
        self
    }

    /// Appends a table.
    pub fn table(&mut self, header: &[&str], rows: Vec<Vec<String>>) -> &mut Self {
        self.blocks.push(Block::Table(header.iter().map(|s| s.to_string()).collect(), rows));
        self
    }

    /// Appends a figure.
    pub fn figure(&mut self, file: &str, caption: &str, svg: String) -> &mut Self {
        self.blocks.push(Block::Figure(file.into(), caption.into(), svg));
        self
    }

    /// Appends a list.
    pub fn list(&mut self, items: Vec<String>) -> &mut Self {
        self.blocks.push(Block::List(items));
        self
    }
}

/// The report as Markdown.
pub fn markdown(title: &str, intro: &str, sections: &[Section]) -> String {
    let mut s = format!("# {title}\n\n{intro}\n");
    for (i, sec) in sections.iter().enumerate() {
        let _ = write!(s, "\n## {}. {}\n\n", i + 1, sec.title);
        for b in &sec.blocks {
            match b {
                Block::Para(t) => {
                    let _ = write!(s, "{t}\n\n");
                }
                Block::Code(t) => {
                    let _ = write!(s, "```text\n{}\n```\n\n", t.trim_end());
                }
                Block::Math(t) => {
                    let _ = write!(s, "$$\n{}\n$$\n\n", t.trim_end());
                }
                Block::Table(h, rows) => {
                    let _ = writeln!(s, "| {} |", h.join(" | "));
                    let _ = writeln!(s, "|{}|", vec!["---"; h.len()].join("|"));
                    for r in rows {
                        let _ = writeln!(s, "| {} |", r.join(" | "));
                    }
                    s.push('\n');
                }
                Block::Figure(file, caption, _) => {
                    let _ = write!(s, "![{caption}]({file})\n\n*{caption}*\n\n");
                }
                Block::List(items) => {
                    for it in items {
                        let _ = writeln!(s, "- {it}");
                    }
                    s.push('\n');
                }
            }
        }
    }
    s
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Inline Markdown to HTML: `code` and **bold** (everything else is escaped text).
fn inline(t: &str) -> String {
    let mut out = String::new();
    let mut code = false;
    let mut bold = false;
    let mut rest = t;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix('`') {
            out.push_str(if code { "</code>" } else { "<code>" });
            code = !code;
            rest = r;
        } else if let (false, Some(r)) = (code, rest.strip_prefix("**")) {
            out.push_str(if bold { "</strong>" } else { "<strong>" });
            bold = !bold;
            rest = r;
        } else {
            let c = rest.chars().next().unwrap_or(' ');
            out.push_str(&escape(&c.to_string()));
            rest = &rest[c.len_utf8()..];
        }
    }
    if code {
        out.push_str("</code>");
    }
    if bold {
        out.push_str("</strong>");
    }
    out
}

/// The report as one self-contained HTML page (SVGs inline, no external resources).
pub fn html(title: &str, intro: &str, sections: &[Section]) -> String {
    let mut s = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n<style>\
         body{{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;line-height:1.45}}\
         pre{{background:#f5f5f5;padding:.6em;overflow-x:auto}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #ccc;padding:.2em .5em}}figure{{margin:1em 0}}svg{{max-width:100%;height:auto}}\
         </style></head><body>\n<h1>{}</h1>\n<p>{}</p>\n",
        escape(title),
        escape(title),
        inline(intro)
    );
    for (i, sec) in sections.iter().enumerate() {
        let _ = writeln!(s, "<h2>{}. {}</h2>", i + 1, escape(&sec.title));
        for b in &sec.blocks {
            match b {
                Block::Para(t) => {
                    let _ = writeln!(s, "<p>{}</p>", inline(t));
                }
                Block::Code(t) | Block::Math(t) => {
                    let _ = writeln!(s, "<pre>{}</pre>", escape(t.trim_end()));
                }
                Block::Table(h, rows) => {
                    s.push_str("<table><tr>");
                    for c in h {
                        let _ = write!(s, "<th>{}</th>", inline(c));
                    }
                    s.push_str("</tr>\n");
                    for r in rows {
                        s.push_str("<tr>");
                        for c in r {
                            let _ = write!(s, "<td>{}</td>", inline(c));
                        }
                        s.push_str("</tr>\n");
                    }
                    s.push_str("</table>\n");
                }
                Block::Figure(_, caption, svg) => {
                    // Drop the XML declaration so the SVG can sit inside HTML.
                    let body = svg.trim_start_matches(|c| c != '<');
                    let body = if body.starts_with("<?xml") {
                        body.split_once("?>").map_or(body, |(_, b)| b)
                    } else {
                        body
                    };
                    let _ = writeln!(
                        s,
                        "<figure>{}<figcaption>{}</figcaption></figure>",
                        body,
                        inline(caption)
                    );
                }
                Block::List(items) => {
                    s.push_str("<ul>");
                    for it in items {
                        let _ = write!(s, "<li>{}</li>", inline(it));
                    }
                    s.push_str("</ul>\n");
                }
            }
        }
    }
    s.push_str("</body></html>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_both_formats() {
        let mut sec = Section::new("Example");
        sec.para("a `code` and **bold** <tag>")
            .table(&["x", "y"], vec![vec!["1".into(), "2".into()]]);
        let md = markdown("T", "intro", &[sec.clone()]);
        assert!(md.contains("## 1. Example") && md.contains("| x | y |"));
        let h = html("T", "intro", &[sec]);
        assert!(
            h.contains("<code>code</code>")
                && h.contains("<strong>bold</strong>")
                && h.contains("&lt;tag&gt;")
        );
    }
}
