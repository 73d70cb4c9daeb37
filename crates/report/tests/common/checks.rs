//! Checks of written reports, shared with urkin-report-run's tests (which include this file).
#![allow(dead_code)]

use std::fs;
use std::path::Path;

/// Every `href="..."` and `src="..."` value in an HTML page.
pub fn html_links(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["href=\"", "src=\""] {
        let mut rest = html;
        while let Some(i) = rest.find(attr) {
            rest = &rest[i + attr.len()..];
            let end = rest.find('"').unwrap();
            out.push(rest[..end].to_string());
            rest = &rest[end..];
        }
    }
    out
}

/// Staging and backup directories a report writer left in `parent`.
pub fn leftovers(parent: &Path) -> Vec<String> {
    fs::read_dir(parent)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp") || n.contains(".old-"))
        .collect()
}

/// Asserts that every link of the HTML page `html` in `dir` resolves: anchors to an `id` of the
/// page, everything else to a file in `dir`. Returns the links.
pub fn check_html_links(html: &str, dir: &Path) -> Vec<String> {
    let links = html_links(html);
    for l in &links {
        if let Some(id) = l.strip_prefix('#') {
            assert!(
                html.contains(&format!("id=\"{id}\"")),
                "dangling anchor {l}"
            );
        } else {
            assert!(dir.join(l).is_file(), "index.html links to missing {l}");
        }
    }
    links
}
