//! Small helpers for Markdown output.

use std::fmt::Write;

/// A Markdown table from a header and rows of cells.
pub fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(header.len()));
    for row in rows {
        let _ = writeln!(out, "| {} |", row.join(" | "));
    }
    out
}

/// Numbers as `[a, b, c]` with `digits` decimals.
pub fn vector(values: &[f64], digits: usize) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:.digits$}")).collect();
    format!("[{}]", items.join(", "))
}

/// A number in compact scientific notation, for quantities spanning many decades.
pub fn sci(value: f64) -> String {
    format!("{value:.3e}")
}
