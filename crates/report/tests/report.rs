//! The report writer: index.md, index.html and manifest.json are written, every link resolves,
//! and failures leave the previous report intact and no staging directories behind.

mod common;

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

use urkin_report::*;

use common::{check_html_links, leftovers};

fn provenance(experiment: &str) -> Provenance {
    Provenance {
        experiment: experiment.into(),
        robots: vec!["ur5e".into(), "tm5".into()],
        seed: Some(42),
        urkin_version: "9.9.9".into(),
    }
}

/// A full report of every plot kind, plus a data file and a table.
fn build(out: &Path, experiment: &str) -> Result<Manifest> {
    let mut w = ReportWriter::create(out, provenance(experiment))?;
    let plots = common::all_plots(w.dir(), experiment)?;
    let mut doc = Document::new(format!("Report <{experiment}> & co"));
    doc.paragraph("Synthetic data; \"quotes\" & <tags> are escaped.");
    doc.table(
        ["plot", "files"],
        plots
            .iter()
            .map(|(k, f)| vec![k.to_string(), format!("{} | {}", f.png, f.svg)]),
    )?;
    for (kind, files) in &plots {
        w.describe_plot(files, kind, None);
        doc.heading(2, *kind)
            .figure(format!("{kind} of {experiment}"), files);
    }
    w.write_file(
        "data.csv",
        b"x,y\n1,2\n",
        "the data",
        Some(provenance("other")),
    )?;
    doc.link("data (CSV)", "data.csv");
    doc.preformatted("urkin paper --json\n");
    w.commit(&doc)
}

fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

/// Every file under `dir`, recursively, relative and `/`-separated, with its bytes.
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(dir: &Path, prefix: &str, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in fs::read_dir(dir).unwrap() {
            let e = e.unwrap();
            let rel = format!("{prefix}{}", e.file_name().to_string_lossy());
            if e.file_type().unwrap().is_dir() {
                walk(&e.path(), &format!("{rel}/"), out);
            } else {
                out.insert(rel, fs::read(e.path()).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, "", &mut out);
    out
}

#[test]
fn report_has_index_files_and_a_complete_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("nested").join("report");
    let manifest = build(&out, "sweep").unwrap();

    let html = fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<title>Report &lt;sweep&gt; &amp; co</title>"));
    assert!(html.contains("&quot;quotes&quot; &amp; &lt;tags&gt;"));
    assert!(html.contains("<nav class=\"toc\">"));
    let links = check_html_links(&html, &out);
    assert!(links.len() > 2 * 7);

    let md = fs::read_to_string(out.join("index.md")).unwrap();
    assert!(md.starts_with("# Report <sweep> & co\n"));
    for (kind, _) in common::all_plots(tmp.path(), "x").unwrap() {
        assert!(md.contains(&format!("## {kind}")));
    }
    let mut rest = md.as_str();
    let mut md_links = 0;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        let end = rest.find(')').unwrap();
        assert!(
            out.join(&rest[..end]).is_file(),
            "index.md links to missing {}",
            &rest[..end]
        );
        md_links += 1;
    }
    assert_eq!(md_links, 2 * 7 + 1);

    // The manifest on disk matches the returned one and lists every other file exactly.
    let on_disk: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(on_disk, serde_json::to_value(&manifest).unwrap());
    assert_eq!(manifest.generator, "urkin-report");
    assert_eq!(manifest.provenance, provenance("sweep"));
    let mut files: Vec<String> = snapshot(&out).into_keys().collect();
    files.retain(|f| f != "manifest.json");
    let listed: Vec<String> = manifest.files.iter().map(|f| f.path.clone()).collect();
    assert_eq!(listed, files);
    for f in &manifest.files {
        assert_eq!(
            f.bytes,
            fs::metadata(out.join(&f.path)).unwrap().len(),
            "{}",
            f.path
        );
        assert!(!f.description.is_empty(), "{} has no description", f.path);
        let expected = if f.path == "data.csv" {
            "other"
        } else {
            "sweep"
        };
        assert_eq!(f.provenance.experiment, expected);
        assert_eq!(f.provenance.seed, Some(42));
        assert_eq!(f.provenance.urkin_version, "9.9.9");
    }
    let kind = |p: &str| {
        manifest
            .files
            .iter()
            .find(|f| f.path == p)
            .unwrap()
            .kind
            .clone()
    };
    assert_eq!(kind("index.html"), "html");
    assert_eq!(kind("index.md"), "markdown");
    assert_eq!(kind("tcp.png"), "png");
    assert_eq!(kind("tcp.svg"), "svg");
    assert_eq!(kind("data.csv"), "csv");
    assert!(leftovers(out.parent().unwrap()).is_empty());
}

#[test]
fn a_second_report_replaces_the_first() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("report");
    build(&out, "first").unwrap();
    // A report with a file the next one does not write (listed in its manifest, so it is the
    // generator's and goes with the report).
    let mut w = ReportWriter::create(&out, provenance("first")).unwrap();
    w.write_file("stale.csv", b"1\n", "from an earlier run", None)
        .unwrap();
    w.commit(&Document::new("first")).unwrap();
    assert!(out.join("stale.csv").is_file());
    build(&out, "second").unwrap();
    assert!(!out.join("stale.csv").exists());
    let html = fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("second") && !html.contains("first"));
    assert!(leftovers(tmp.path()).is_empty());
}

#[test]
fn a_failure_midway_leaves_the_previous_report_intact() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("report");
    build(&out, "good").unwrap();
    let before = snapshot(&out);

    // A plot fails halfway through building the next report: the writer is dropped.
    let result: Result<()> = (|| {
        let w = ReportWriter::create(&out, provenance("bad"))?;
        common::all_plots(w.dir(), "bad")?;
        assert_eq!(
            leftovers(tmp.path()).len(),
            1,
            "staging dir exists while building"
        );
        tcp_path(w.dir(), "broken", "t", "base", &[[f64::NAN, 0.0, 0.0]])?;
        unreachable!("the bad plot must fail");
    })();
    assert!(matches!(result, Err(ReportError::InvalidData { .. })));
    assert_eq!(snapshot(&out), before);
    assert!(
        leftovers(tmp.path()).is_empty(),
        "{:?}",
        leftovers(tmp.path())
    );

    // The commit itself fails: the document links to a file that was never written.
    let mut w = ReportWriter::create(&out, provenance("bad")).unwrap();
    let files = common::all_plots(w.dir(), "bad").unwrap();
    w.describe_plot(&files[0].1, "x", None);
    let mut doc = Document::new("bad");
    doc.figure(
        "missing",
        &PlotFiles {
            png: "missing.png".into(),
            svg: "missing.svg".into(),
        },
    );
    let err = w.commit(&doc).unwrap_err();
    assert!(err.to_string().contains("missing.png"), "{err}");
    assert_eq!(snapshot(&out), before);
    assert!(leftovers(tmp.path()).is_empty());
}

#[test]
fn refuses_to_replace_what_is_not_a_report() {
    let tmp = tempfile::tempdir().unwrap();
    let precious = tmp.path().join("precious");
    fs::create_dir(&precious).unwrap();
    fs::write(precious.join("thesis.tex"), "years of work").unwrap();
    let err = ReportWriter::create(&precious, provenance("x")).unwrap_err();
    assert!(err.to_string().contains("not an urkin report"), "{err}");
    let file = tmp.path().join("file");
    fs::write(&file, "data").unwrap();
    assert!(ReportWriter::create(&file, provenance("x")).is_err());
    assert_eq!(
        fs::read_to_string(precious.join("thesis.tex")).unwrap(),
        "years of work"
    );
    // An empty directory is fine.
    let empty = tmp.path().join("empty");
    fs::create_dir(&empty).unwrap();
    let w = ReportWriter::create(&empty, provenance("x")).unwrap();
    w.commit(&Document::new("empty report")).unwrap();
    assert!(empty.join("manifest.json").is_file());
    assert!(leftovers(tmp.path()).is_empty());
}

#[test]
fn refuses_to_replace_a_report_holding_files_it_did_not_write() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("report");
    build(&out, "first").unwrap();
    fs::write(out.join("NOTES.txt"), "my notes").unwrap();
    fs::create_dir(out.join("mydata")).unwrap();
    fs::write(out.join("mydata").join("important.csv"), "a,b\n1,2\n").unwrap();
    fs::create_dir(out.join("empty-dir")).unwrap();
    let before = tree(&out);

    let err = build(&out, "second").unwrap_err().to_string();
    for name in [
        "NOTES.txt",
        "mydata/important.csv",
        "empty-dir/",
        "manifest.json does not list",
    ] {
        assert!(err.contains(name), "`{err}` does not mention {name}");
    }
    assert!(!err.contains('\n'));
    // Nothing was deleted or changed, and no staging directory is left behind.
    assert_eq!(tree(&out), before);
    assert!(out.join("empty-dir").is_dir());
    assert_eq!(
        fs::read_to_string(out.join("mydata").join("important.csv")).unwrap(),
        "a,b\n1,2\n"
    );
    assert!(leftovers(tmp.path()).is_empty());

    // More than a few foreign files: the first five are named and the count given.
    for k in 0..7 {
        fs::write(out.join(format!("extra{k}.txt")), "x").unwrap();
    }
    let err = ReportWriter::create(&out, provenance("x"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("10 in all") && !err.contains("extra6"),
        "{err}"
    );

    // With the user's files moved out, the report is replaced as before.
    for k in 0..7 {
        fs::remove_file(out.join(format!("extra{k}.txt"))).unwrap();
    }
    fs::remove_file(out.join("NOTES.txt")).unwrap();
    fs::remove_dir_all(out.join("mydata")).unwrap();
    fs::remove_dir(out.join("empty-dir")).unwrap();
    // What a desktop leaves in a folder it showed does not count as the user's files.
    fs::write(out.join(".DS_Store"), "finder").unwrap();
    fs::write(out.join("Thumbs.db"), "explorer").unwrap();
    fs::write(out.join("._index.html"), "fork").unwrap();
    build(&out, "second").unwrap();
    let html = fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("second"));
    assert!(leftovers(tmp.path()).is_empty());
}

#[test]
fn a_file_written_twice_is_refused_at_commit() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("report");
    build(&out, "good").unwrap();
    let before = snapshot(&out);
    for (first, second) in [("a-b-c.csv", "a-b-c.csv"), ("Map.csv", "map.csv")] {
        let mut w = ReportWriter::create(&out, provenance("x")).unwrap();
        w.write_file(
            first,
            b"1",
            "map of experiment a, sweep b-c",
            Some(provenance("a")),
        )
        .unwrap();
        w.write_file(
            second,
            b"2",
            "map of experiment a-b, sweep c",
            Some(provenance("a-b")),
        )
        .unwrap();
        let mut doc = Document::new("collide");
        doc.link("data", second);
        let err = w.commit(&doc).unwrap_err().to_string();
        for needle in [
            first,
            second,
            "experiment a)",
            "experiment a-b)",
            "written twice",
        ] {
            assert!(err.contains(needle), "`{err}` does not mention {needle}");
        }
        assert_eq!(snapshot(&out), before);
        assert!(leftovers(tmp.path()).is_empty());
    }
}

/// A report run killed outright leaves its staging directory; the next writer beside it removes
/// it (its process is gone) and leaves a live run's, and the previous report, alone.
#[test]
fn a_new_writer_removes_the_staging_dir_of_a_killed_run() {
    let Some(namespace) = std::fs::read_link("/proc/self/ns/pid").ok().and_then(|l| {
        l.to_str()?
            .strip_prefix("pid:[")?
            .strip_suffix(']')?
            .parse::<u64>()
            .ok()
    }) else {
        return; // No /proc: nothing can be checked, and nothing is removed.
    };
    let tmp = tempfile::tempdir().unwrap();
    let dead_pid: u64 = std::fs::read_to_string("/proc/sys/kernel/pid_max")
        .unwrap()
        .trim()
        .parse::<u64>()
        .unwrap()
        + 1;
    let killed = tmp
        .path()
        .join(format!(".r.urkin-{namespace}-{dead_pid}.0.tmp"));
    let live = tmp.path().join(format!(".r.urkin-{namespace}-1.0.tmp"));
    for dir in [&killed, &live] {
        std::fs::create_dir(dir).unwrap();
        std::fs::write(dir.join("index.md"), "partial").unwrap();
    }
    let w = ReportWriter::create(tmp.path().join("r"), provenance("x")).unwrap();
    assert!(!killed.exists(), "the killed run's staging directory stays");
    assert!(
        live.join("index.md").is_file(),
        "a live process's directory was touched"
    );
    drop(w);
}

#[test]
fn dropping_an_uncommitted_writer_removes_its_staging_dir() {
    let tmp = tempfile::tempdir().unwrap();
    let w = ReportWriter::create(tmp.path().join("r"), provenance("x")).unwrap();
    let staging = w.dir().to_path_buf();
    assert!(staging.is_dir());
    assert!(
        staging
            .file_name()
            .unwrap()
            .to_string_lossy()
            .starts_with(".r.urkin-")
    );
    drop(w);
    assert!(!staging.exists());
    assert!(!tmp.path().join("r").exists());
}
