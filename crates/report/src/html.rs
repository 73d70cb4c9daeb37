//! Self-contained HTML rendering of a [`Document`]: inline CSS, a table of contents, figures as
//! relative `<img src="x.png">` links (the files sit beside the page), everything escaped.

use crate::document::{Block, Document};

const CSS: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1100px;\
margin:2em auto;padding:0 1em;color:#1a1a1a;line-height:1.5}\
h1{border-bottom:2px solid #ddd;padding-bottom:.3em}h2{border-bottom:1px solid #eee;margin-top:2em}\
table{border-collapse:collapse;margin:1em 0;font-size:.95em}\
th,td{border:1px solid #ccc;padding:.3em .7em;text-align:left}th{background:#f3f3f3}\
tr:nth-child(even) td{background:#fafafa}\
figure{margin:1.5em 0;text-align:center}figure img{max-width:100%;height:auto;border:1px solid #eee}\
figcaption{font-style:italic;color:#444;margin-top:.4em}\
pre{background:#f6f8fa;padding:.8em;overflow:auto;border-radius:4px}\
nav.toc{background:#fafafa;border:1px solid #eee;padding:.5em 1.5em;display:inline-block}\
nav.toc ul{padding-left:1.2em;margin:.3em 0}";

/// Escapes text for HTML element content and attribute values.
pub fn escape(t: &str) -> String {
    let mut s = String::with_capacity(t.len());
    for c in t.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&#39;"),
            c => s.push(c),
        }
    }
    s
}

/// A URL-fragment-safe id from heading text, unique among `used`.
fn slug(text: &str, used: &mut Vec<String>) -> String {
    let mut s = String::new();
    for c in text.chars().flat_map(char::to_lowercase) {
        if c.is_ascii_alphanumeric() {
            s.push(c);
        } else if !s.ends_with('-') {
            s.push('-');
        }
    }
    let base = s.trim_matches('-').to_string();
    let base = if base.is_empty() {
        "section".to_string()
    } else {
        base
    };
    let mut id = base.clone();
    let mut n = 2;
    while used.contains(&id) {
        id = format!("{base}-{n}");
        n += 1;
    }
    used.push(id.clone());
    id
}

impl Document {
    /// Renders the document as one self-contained HTML page (no scripts, no external CSS).
    pub fn to_html(&self) -> String {
        let mut used = Vec::new();
        let ids: Vec<Option<String>> = self
            .blocks
            .iter()
            .map(|b| match b {
                Block::Heading { text, .. } => Some(slug(text, &mut used)),
                _ => None,
            })
            .collect();
        let mut h = String::new();
        h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
        h.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
        h.push_str(&format!("<title>{}</title>\n", escape(&self.title)));
        h.push_str(&format!("<style>{CSS}</style>\n</head>\n<body>\n"));
        h.push_str(&format!("<h1>{}</h1>\n", escape(&self.title)));

        let toc: Vec<(u8, &str, &str)> = self
            .blocks
            .iter()
            .zip(&ids)
            .filter_map(|(b, id)| match (b, id) {
                (Block::Heading { level, text }, Some(id)) => {
                    Some((*level, text.as_str(), id.as_str()))
                }
                _ => None,
            })
            .collect();
        if !toc.is_empty() {
            h.push_str("<nav class=\"toc\"><strong>Contents</strong>\n<ul>\n");
            for (level, text, id) in &toc {
                let indent = f64::from(level.saturating_sub(2)) * 1.2;
                h.push_str(&format!(
                    "<li style=\"margin-left:{indent:.1}em\"><a href=\"#{id}\">{}</a></li>\n",
                    escape(text)
                ));
            }
            h.push_str("</ul></nav>\n");
        }

        let mut fig_no = 0;
        for (b, id) in self.blocks.iter().zip(&ids) {
            match b {
                Block::Heading { level, text } => {
                    h.push_str(&format!(
                        "<h{level} id=\"{}\">{}</h{level}>\n",
                        id.as_deref().unwrap_or_default(),
                        escape(text)
                    ));
                }
                Block::Paragraph(p) => h.push_str(&format!("<p>{}</p>\n", escape(p))),
                Block::Table(t) => {
                    h.push_str("<table>\n<thead><tr>");
                    for c in &t.headers {
                        h.push_str(&format!("<th>{}</th>", escape(c)));
                    }
                    h.push_str("</tr></thead>\n<tbody>\n");
                    for r in &t.rows {
                        h.push_str("<tr>");
                        for c in r {
                            h.push_str(&format!("<td>{}</td>", escape(c)));
                        }
                        h.push_str("</tr>\n");
                    }
                    h.push_str("</tbody>\n</table>\n");
                }
                Block::Figure(f) => {
                    fig_no += 1;
                    h.push_str(&format!(
                        "<figure id=\"figure-{fig_no}\">\n<a href=\"{svg}\"><img src=\"{png}\" alt=\"{cap}\"></a>\n\
                         <figcaption>Figure {fig_no}: {cap} (<a href=\"{svg}\">SVG</a>)</figcaption>\n</figure>\n",
                        svg = escape(&f.svg),
                        png = escape(&f.png),
                        cap = escape(&f.caption),
                    ));
                }
                Block::Link { text, href } => h.push_str(&format!(
                    "<p><a href=\"{}\">{}</a></p>\n",
                    escape(href),
                    escape(text)
                )),
                Block::Preformatted(p) => h.push_str(&format!("<pre>{}</pre>\n", escape(p))),
            }
        }
        h.push_str("</body>\n</html>\n");
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn html_escapes_and_has_toc() {
        let mut d = Document::new("A <b> & 'c'");
        d.heading(2, "Maps & more").heading(2, "Maps & more");
        d.paragraph("<script>");
        let h = d.to_html();
        assert!(h.contains("<title>A &lt;b&gt; &amp; &#39;c&#39;</title>"));
        assert!(h.contains("href=\"#maps-more\""));
        assert!(h.contains("id=\"maps-more-2\""));
        assert!(h.contains("<p>&lt;script&gt;</p>"));
        assert!(!h.contains("<script>"));
    }
}
