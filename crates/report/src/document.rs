//! The report's content model: headings, paragraphs, tables, figures, links and preformatted
//! text, rendered to Markdown ([`Document::to_markdown`]) and to a self-contained HTML page
//! ([`Document::to_html`], in [`crate::html`]).

use crate::error::{ReportError, Result};
use crate::style::PlotFiles;

/// A Markdown/HTML table: a header row and rows of plain-text cells.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Table {
    /// Column headers.
    pub headers: Vec<String>,
    /// Rows, each with exactly `headers.len()` cells.
    pub rows: Vec<Vec<String>>,
}

/// A figure: both renderings of one plot and its caption.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FigureRef {
    /// Caption (plain text).
    pub caption: String,
    /// PNG file name, relative to the report directory.
    pub png: String,
    /// SVG file name, relative to the report directory.
    pub svg: String,
}

/// One block of a [`Document`]. All text is plain text; the renderers escape it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Block {
    /// A section heading, level 2 to 6 (level 1 is the document title).
    Heading {
        /// 2..=6.
        level: u8,
        /// Heading text.
        text: String,
    },
    /// A paragraph of plain text.
    Paragraph(String),
    /// A table.
    Table(Table),
    /// A figure.
    Figure(FigureRef),
    /// A link to a file in the report (e.g. a CSV of the data behind a plot).
    Link {
        /// Link text.
        text: String,
        /// File name relative to the report directory.
        href: String,
    },
    /// Preformatted text (a code block), e.g. a command line or a plan summary.
    Preformatted(String),
}

/// A report document: a title and a sequence of blocks.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Document {
    /// Document title (the `#` heading and the HTML `<title>`).
    pub title: String,
    /// Content, in order.
    pub blocks: Vec<Block>,
}

impl Document {
    /// An empty document with this title.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            blocks: Vec::new(),
        }
    }

    /// Appends a heading; `level` is clamped to 2..=6.
    pub fn heading(&mut self, level: u8, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Heading {
            level: level.clamp(2, 6),
            text: text.into(),
        });
        self
    }

    /// Appends a paragraph.
    pub fn paragraph(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Paragraph(text.into()));
        self
    }

    /// Appends a table. Errors if there are no headers or a row has the wrong number of cells.
    pub fn table<S: Into<String>>(
        &mut self,
        headers: impl IntoIterator<Item = S>,
        rows: impl IntoIterator<Item = Vec<String>>,
    ) -> Result<&mut Self> {
        let headers: Vec<String> = headers.into_iter().map(Into::into).collect();
        if headers.is_empty() {
            return Err(ReportError::InvalidDocument("table without headers".into()));
        }
        let rows: Vec<Vec<String>> = rows.into_iter().collect();
        if let Some((i, r)) = rows
            .iter()
            .enumerate()
            .find(|(_, r)| r.len() != headers.len())
        {
            return Err(ReportError::InvalidDocument(format!(
                "table `{}`: row {i} has {} cells, expected {}",
                headers.join(" | "),
                r.len(),
                headers.len()
            )));
        }
        self.blocks.push(Block::Table(Table { headers, rows }));
        Ok(self)
    }

    /// Appends a figure for a plot's files.
    pub fn figure(&mut self, caption: impl Into<String>, files: &PlotFiles) -> &mut Self {
        self.blocks.push(Block::Figure(FigureRef {
            caption: caption.into(),
            png: files.png.clone(),
            svg: files.svg.clone(),
        }));
        self
    }

    /// Appends a link to a file in the report.
    pub fn link(&mut self, text: impl Into<String>, href: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Link {
            text: text.into(),
            href: href.into(),
        });
        self
    }

    /// Appends preformatted text.
    pub fn preformatted(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Preformatted(text.into()));
        self
    }

    /// Every file the document links to (figure PNGs and SVGs, link targets), in order.
    pub fn linked_files(&self) -> Vec<&str> {
        let mut out = Vec::new();
        for b in &self.blocks {
            match b {
                Block::Figure(f) => {
                    out.push(f.png.as_str());
                    out.push(f.svg.as_str());
                }
                Block::Link { href, .. } => out.push(href.as_str()),
                _ => {}
            }
        }
        out
    }

    /// Renders the document as Markdown; figures become relative PNG images `![caption](x.png)`
    /// followed by a link to the SVG.
    pub fn to_markdown(&self) -> String {
        let mut s = format!("# {}\n", md_inline(&self.title));
        for b in &self.blocks {
            s.push('\n');
            match b {
                Block::Heading { level, text } => {
                    s.push_str(&"#".repeat(*level as usize));
                    s.push(' ');
                    s.push_str(&md_inline(text));
                    s.push('\n');
                }
                Block::Paragraph(p) => {
                    s.push_str(p.trim_end());
                    s.push('\n');
                }
                Block::Table(t) => {
                    s.push_str(&md_row(&t.headers));
                    s.push('|');
                    for _ in &t.headers {
                        s.push_str("---|");
                    }
                    s.push('\n');
                    for r in &t.rows {
                        s.push_str(&md_row(r));
                    }
                }
                Block::Figure(f) => {
                    s.push_str(&format!(
                        "![{}]({})\n\n*{}* ([SVG]({}))\n",
                        md_bracket(&f.caption),
                        md_dest(&f.png),
                        md_inline(&f.caption),
                        md_dest(&f.svg)
                    ));
                }
                Block::Link { text, href } => {
                    s.push_str(&format!("[{}]({})\n", md_bracket(text), md_dest(href)));
                }
                Block::Preformatted(p) => {
                    let mut fence = "```".to_string();
                    while p.contains(&fence) {
                        fence.push('`');
                    }
                    s.push_str(&format!(
                        "{fence}text\n{}\n{fence}\n",
                        p.trim_end_matches('\n')
                    ));
                }
            }
        }
        s
    }
}

/// Text on one line (newlines become spaces).
fn md_inline(t: &str) -> String {
    t.replace(['\r', '\n'], " ")
}

/// Text inside `[...]`.
fn md_bracket(t: &str) -> String {
    md_inline(t).replace('[', "\\[").replace(']', "\\]")
}

/// A link destination; wrapped in `<...>` when it holds spaces or parentheses.
fn md_dest(d: &str) -> String {
    if d.contains([' ', '(', ')']) {
        format!("<{d}>")
    } else {
        d.to_string()
    }
}

/// One table row, `|` escaped.
fn md_row(cells: &[String]) -> String {
    let mut s = String::from("|");
    for c in cells {
        s.push(' ');
        s.push_str(&md_inline(c).replace('|', "\\|"));
        s.push_str(" |");
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_has_tables_figures_and_fences() {
        let mut d = Document::new("T");
        d.heading(2, "Maps")
            .paragraph("text")
            .figure(
                "a [b]",
                &PlotFiles {
                    png: "m.png".into(),
                    svg: "m.svg".into(),
                },
            )
            .preformatted("x ``` y");
        d.table(["a", "b|c"], vec![vec!["1".into(), "2".into()]])
            .unwrap();
        let md = d.to_markdown();
        assert!(md.starts_with("# T\n"));
        assert!(md.contains("## Maps"));
        assert!(md.contains("![a \\[b\\]](m.png)"));
        assert!(md.contains("| a | b\\|c |\n|---|---|\n| 1 | 2 |"));
        assert!(md.contains("````text\nx ``` y\n````"));
        assert!(d.table(["a"], vec![vec!["1".into(), "2".into()]]).is_err());
        assert_eq!(d.linked_files(), vec!["m.png", "m.svg"]);
    }
}
