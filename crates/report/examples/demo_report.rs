//! Writes a demo report of every plot kind from synthetic data:
//! `cargo run -p urkin-report --example demo_report -- OUT_DIR`.

#[path = "../tests/common/mod.rs"]
mod common;

use urkin_report::{Document, Provenance, ReportWriter};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/urkin-report-demo".to_string());
    let provenance = Provenance {
        experiment: "synthetic demo".into(),
        robots: vec!["none".into()],
        seed: None,
        urkin_version: env!("CARGO_PKG_VERSION").into(),
    };
    let mut writer = ReportWriter::create(&out, provenance)?;
    let plots = common::all_plots(writer.dir(), "Synthetic demo")?;
    let mut doc = Document::new("urkin-report demo");
    doc.paragraph("Every plot kind, drawn from made-up data.");
    for (kind, files) in &plots {
        writer.describe_plot(files, kind, None);
        doc.heading(2, *kind).figure(*kind, files);
    }
    let manifest = writer.commit(&doc)?;
    println!("wrote {} files to {out}", manifest.files.len());
    Ok(())
}
