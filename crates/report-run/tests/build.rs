//! The whole report on a tiny set: every image valid, non-blank and with text, every link of the
//! HTML resolving, a complete manifest with provenance, `--from` rebuilding the same figures, and
//! bad inputs failing before anything is written.

#[path = "../../report/tests/common/checks.rs"]
mod checks;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use urkin_report_run::{BuildOptions, ReportSet, SetSource, build_report, load_set, preset_robot};

use checks::{check_html_links, leftovers};

const TINY_EXPERIMENT: &str = r#"
name = "tiny-ur5e"
robot = "ur5e"
previous = "ur-home"

[[sweep]]
name = "z0.4"
region = { type = "slice", origin = [0.0, 0.0, 0.4], u_axis = [1.0, 0.0, 0.0], v_axis = [0.0, 1.0, 0.0], u_range = [-1.0, 1.0], v_range = [-1.0, 1.0], resolution = 0.1 }
orientations = { type = "fixed", rotation_vector = [0.0, 1.5707963267948966, 0.0] }

[[sweep]]
name = "xz"
region = { type = "slice", origin = [0.0, 0.0, 0.0], u_axis = [1.0, 0.0, 0.0], v_axis = [0.0, 0.0, 1.0], u_range = [-1.0, 1.0], v_range = [-0.6, 1.2], resolution = 0.1 }
orientations = { type = "fixed", rotation_vector = [0.0, 3.141592653589793, 0.0] }

[paths]
count = 4
seed = 3
length_m = [0.1, 0.3]
rotation_rad = [0.0, 0.3]
"#;

/// Writes a tiny set (a coarse map experiment, the paper's poses, the clean path) into `dir`.
fn write_set(dir: &Path) -> PathBuf {
    fs::write(dir.join("tiny.toml"), TINY_EXPERIMENT).unwrap();
    fs::write(
        dir.join("poses.toml"),
        include_str!("../../../experiments/paper-poses.toml"),
    )
    .unwrap();
    fs::write(
        dir.join("path.toml"),
        include_str!("../../../experiments/plan-clean.toml"),
    )
    .unwrap();
    let set = dir.join("set.toml");
    fs::write(
        &set,
        "name = \"tiny\"\ntitle = \"Tiny report\"\nexperiments = [\"poses.toml\", \"tiny.toml\"]\n\
         trajectory = \"path.toml\"\n[maps]\nnear_singular = 0.01\n",
    )
    .unwrap();
    set
}

fn load(set: &Path) -> ReportSet {
    load_set(&SetSource::File(set.to_path_buf()), &preset_robot).unwrap()
}

fn options(out: &Path, from: Option<PathBuf>) -> BuildOptions<'static> {
    BuildOptions {
        out: out.to_path_buf(),
        from,
        threads: Some(2),
        resolve_robot: &preset_robot,
        command: None,
    }
}

/// Every file under `dir`, relative, `/`-separated, with its bytes.
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(dir: &Path, prefix: &str, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in fs::read_dir(dir).unwrap() {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            let rel = if prefix.is_empty() {
                name
            } else {
                format!("{prefix}/{name}")
            };
            if e.path().is_dir() {
                walk(&e.path(), &rel, out);
            } else {
                out.insert(rel, fs::read(e.path()).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, "", &mut out);
    out
}

/// Decodes a PNG to RGB(A) bytes, checks it is non-blank and has dark (text) pixels in the title
/// strip.
fn check_png(name: &str, bytes: &[u8]) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder
        .read_info()
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut buf)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(
        info.width >= 400 && info.height >= 300,
        "{name}: tiny image"
    );
    let channels = info.color_type.samples();
    assert!(channels >= 3, "{name}: not RGB");
    let px = |x: u32, y: u32| {
        let i = ((y * info.width + x) as usize) * channels;
        (buf[i], buf[i + 1], buf[i + 2])
    };
    let mut colours = std::collections::HashSet::new();
    for y in (0..info.height).step_by(3) {
        for x in (0..info.width).step_by(3) {
            colours.insert(px(x, y));
        }
    }
    assert!(
        colours.len() > 5,
        "{name}: blank image ({} colours)",
        colours.len()
    );
    let mut dark_in_title = 0;
    for y in 0..40.min(info.height) {
        for x in 0..info.width {
            let (r, g, b) = px(x, y);
            if r < 80 && g < 80 && b < 80 {
                dark_in_title += 1;
            }
        }
    }
    assert!(dark_in_title > 200, "{name}: no title text drawn");
}

#[test]
fn tiny_report_is_complete_and_rebuilds_from_its_data() {
    let tmp = tempfile::tempdir().unwrap();
    let set = load(&write_set(tmp.path()));
    let out = tmp.path().join("reports").join("tiny");
    let outcome = build_report(&set, &options(&out, None)).unwrap();
    assert_eq!(outcome.index_html, out.join("index.html"));
    let files = tree(&out);

    // Every figure kind is there, and the data and trajectory files.
    for f in [
        "tiny-ur5e-z0.4-margin.png",
        "tiny-ur5e-z0.4-detj.svg",
        "tiny-ur5e-xz-solutions.png",
        "tiny-ur5e-xz-agreement.png",
        "tiny-ur5e-agreement-rate.png",
        "tiny-ur5e-paths-travel.png",
        "tiny-ur5e-paths-largest-step.png",
        "path-q.png",
        "path-qd.png",
        "path-qdd.png",
        "path-jerk.png",
        "path-tcp.png",
        "data/tiny-ur5e/z0.4.parquet",
        "data/tiny-ur5e/paths.parquet",
        "data/tiny-ur5e/run.json",
        "data/paper-poses/table2.parquet",
        "trajectory/path.csv",
        "trajectory/path.mcap",
        "trajectory/path.script",
        "index.md",
        "index.html",
        "manifest.json",
    ] {
        assert!(files.contains_key(f), "missing {f}");
    }
    let pngs: Vec<&String> = files.keys().filter(|f| f.ends_with(".png")).collect();
    let svgs: Vec<&String> = files.keys().filter(|f| f.ends_with(".svg")).collect();
    assert!(pngs.len() >= 13, "{pngs:?}");
    assert_eq!(pngs.len(), svgs.len());
    for f in &pngs {
        check_png(f, &files[*f]);
    }
    for f in &svgs {
        let text = String::from_utf8(files[*f].clone()).unwrap();
        assert!(text.starts_with("<svg") || text.contains("<svg"), "{f}");
        assert!(text.contains("<text"), "{f}: no text");
        // Every title names the robot (maps, charts) or the trajectory on it.
        assert!(
            text.contains("ur5e") || text.contains("ur5-paper"),
            "{f}: no title"
        );
        assert!(
            text.contains("(m)") || text.contains("(rad") || text.contains("(-"),
            "{f}: no axis label with a unit"
        );
    }

    // Every link of the HTML and the Markdown resolves.
    let html = String::from_utf8(files["index.html"].clone()).unwrap();
    let links = check_html_links(&html, &out);
    assert!(links.len() > 30);
    assert!(links.iter().any(|l| l == "trajectory/path.mcap"));
    let md = String::from_utf8(files["index.md"].clone()).unwrap();
    for section in [
        "## The paper's experiment: pose by pose",
        "## Singularity maps",
        "## Number of valid IK solutions",
        "## Algorithm 1 vs 2 agreement",
        "## Path statistics per strategy",
        "## Example trajectory",
        "## Run time",
    ] {
        assert!(md.contains(section), "index.md lacks {section}");
    }
    assert!(md.contains("The algorithms disagree on tests 7, 8, 9."));

    // The manifest lists every other file, with provenance.
    let manifest: serde_json::Value = serde_json::from_slice(&files["manifest.json"]).unwrap();
    let listed: Vec<&str> = manifest["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["path"].as_str().unwrap())
        .collect();
    let on_disk: Vec<&str> = files
        .keys()
        .map(String::as_str)
        .filter(|f| *f != "manifest.json")
        .collect();
    assert_eq!(listed, on_disk);
    for f in manifest["files"].as_array().unwrap() {
        let p = &f["provenance"];
        assert!(!p["urkin_version"].as_str().unwrap().is_empty(), "{f}");
        assert!(!p["experiment"].as_str().unwrap().is_empty(), "{f}");
        assert!(!p["robots"].as_array().unwrap().is_empty(), "{f}");
        assert!(!f["description"].as_str().unwrap().is_empty(), "{f}");
    }
    let entry = |path: &str| {
        manifest["files"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["path"] == path)
            .unwrap()
            .clone()
    };
    let travel = entry("tiny-ur5e-paths-travel.png");
    assert_eq!(travel["provenance"]["experiment"], "tiny-ur5e");
    assert_eq!(travel["provenance"]["seed"], 3);
    assert_eq!(travel["provenance"]["robots"][0], "ur5e");
    let table = entry("data/paper-poses/table2.parquet");
    assert_eq!(table["provenance"]["robots"][0], "ur5-paper");
    assert_eq!(entry("trajectory/path.csv")["kind"], "csv");

    // Rebuilding from the report's own data recomputes nothing and draws the same figures.
    let out2 = tmp.path().join("rebuilt");
    build_report(&set, &options(&out2, Some(out.join("data")))).unwrap();
    let files2 = tree(&out2);
    let a: Vec<&String> = files.keys().collect();
    let b: Vec<&String> = files2.keys().collect();
    assert_eq!(a, b);
    for (name, bytes) in &files {
        if name.ends_with(".png") || name.ends_with(".svg") || name.starts_with("data/") {
            assert!(files2[name] == *bytes, "{name} differs after --from");
        }
    }
    let md2 = String::from_utf8(files2["index.md"].clone()).unwrap();
    assert!(md2.contains("stored results"));
    assert!(md2.contains("read stored results"));

    // Stored results whose sweeps are split into part files give the same figures.
    let parted = tmp.path().join("parted");
    copy_tree(&out.join("data"), &parted);
    let text = fs::read_to_string(parted.join("tiny-ur5e/experiment.toml")).unwrap();
    let experiment = urkin_formats::parse_experiment(&text, |name| {
        urkin_kinematics::RobotModel::preset(name).map_err(|e| e.to_string())
    })
    .unwrap();
    let sweep_options = urkin_analysis::SweepOptions {
        chunk_rows: 100,
        part_row_groups: 1,
        ..urkin_analysis::SweepOptions::default()
    };
    let run = urkin_analysis::run_experiment(
        &experiment,
        &text,
        &parted.join("tiny-ur5e"),
        &sweep_options,
    )
    .unwrap();
    assert!(run.manifest.sweeps.iter().all(|r| r.files.len() >= 4));
    assert!(!parted.join("tiny-ur5e/z0.4.parquet").exists());
    let out3 = tmp.path().join("from-parts");
    build_report(&set, &options(&out3, Some(parted))).unwrap();
    let files3 = tree(&out3);
    for (name, bytes) in &files {
        if name.ends_with(".png") || name.ends_with(".svg") {
            assert!(
                files3[name] == *bytes,
                "{name} differs when read from parts"
            );
        }
    }
    assert!(files3.contains_key("data/tiny-ur5e/z0.4.part-1-of-5.parquet"));

    // Building again in place replaces the report, from its own data.
    build_report(&set, &options(&out, Some(out.join("data")))).unwrap();
    assert!(out.join("index.html").is_file());
    assert!(leftovers(out.parent().unwrap()).is_empty());
}

/// A set with only a trajectory, on a Techman arm: the report exports its CSV and MCAP and no
/// URScript, which a UR controller would read as another configuration, and says nothing of one.
#[test]
fn a_techman_trajectory_is_reported_without_urscript() {
    let tmp = tempfile::tempdir().unwrap();
    let start = "[0.3, 0.4, 1.6, -0.4, 1.55, 0.0]";
    fs::write(
        tmp.path().join("tm.toml"),
        format!(
            "robot = \"tm5-900\"\nstart = {start}\n[[segments]]\ntype = \"lin\"\n\
             pose = [0.55, 0.073444, 0.252894, -1.854113, -2.51434, 0.036713]\n\
             max_linear_speed = 0.25\n[[segments]]\ntype = \"ptp\"\njoints = {start}\n"
        ),
    )
    .unwrap();
    let set = tmp.path().join("set.toml");
    fs::write(
        &set,
        "name = \"tm\"\ntitle = \"Techman trajectory\"\nexperiments = []\n\
         trajectory = \"tm.toml\"\n",
    )
    .unwrap();
    let out = tmp.path().join("reports").join("tm");
    build_report(&load(&set), &options(&out, None)).unwrap();
    let files = tree(&out);
    let exported: Vec<&String> = files
        .keys()
        .filter(|f| f.starts_with("trajectory/"))
        .collect();
    assert_eq!(exported, ["trajectory/tm.csv", "trajectory/tm.mcap"]);
    let manifest = String::from_utf8(files["manifest.json"].clone()).unwrap();
    for page in ["index.md", "index.html"] {
        let text = String::from_utf8(files[page].clone()).unwrap();
        assert!(text.contains("tm5-900"), "{page}");
        assert!(text.contains("trajectory/tm.mcap"), "{page}");
        assert!(
            !text.contains("URScript") && !text.contains(".script"),
            "{page}"
        );
    }
    assert!(!manifest.contains(".script"), "{manifest}");
}

fn copy_tree(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for entry in fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            fs::copy(entry.path(), &target).unwrap();
        }
    }
}

#[test]
fn bad_inputs_fail_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let set_path = write_set(tmp.path());

    // A previous report to keep intact: a minimal one built from the paper's poses only.
    let small = tmp.path().join("small.toml");
    fs::write(
        &small,
        "name = \"small\"\ntitle = \"Small\"\nexperiments = [\"poses.toml\"]\n",
    )
    .unwrap();
    let out = tmp.path().join("out").join("report");
    build_report(&load(&small), &options(&out, None)).unwrap();
    let before = tree(&out);

    // A bad experiment: an unknown field. The error names the file and the field; loading
    // fails before any computation.
    fs::write(
        tmp.path().join("tiny.toml"),
        TINY_EXPERIMENT.replace(
            "previous = \"ur-home\"",
            "previous = \"ur-home\"\nrobto = 1",
        ),
    )
    .unwrap();
    let err = load_set(&SetSource::File(set_path.clone()), &preset_robot)
        .unwrap_err()
        .to_string();
    assert!(err.contains("tiny.toml") && err.contains("robto"), "{err}");
    assert!(!err.contains('\n'));

    // A bad value deeper in: a negative resolution.
    fs::write(
        tmp.path().join("tiny.toml"),
        TINY_EXPERIMENT.replace("resolution = 0.1 }", "resolution = -0.1 }"),
    )
    .unwrap();
    let err = load_set(&SetSource::File(set_path.clone()), &preset_robot)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("tiny.toml") && err.contains("resolution"),
        "{err}"
    );

    // A bad path file.
    fs::write(tmp.path().join("tiny.toml"), TINY_EXPERIMENT).unwrap();
    fs::write(
        tmp.path().join("path.toml"),
        "robot = \"ur5e\"\nstrat = 1\n",
    )
    .unwrap();
    let err = load_set(&SetSource::File(set_path.clone()), &preset_robot)
        .unwrap_err()
        .to_string();
    assert!(err.contains("path.toml"), "{err}");

    // --from a directory without results: nothing is written, the previous report stays.
    fs::write(
        tmp.path().join("path.toml"),
        include_str!("../../../experiments/plan-clean.toml"),
    )
    .unwrap();
    let set = load(&set_path);
    let empty = tmp.path().join("no-results");
    fs::create_dir(&empty).unwrap();
    let err = build_report(&set, &options(&out, Some(empty)))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("run.json") && err.contains("without --from"),
        "{err}"
    );
    assert_eq!(tree(&out), before, "the previous report changed");
    assert!(leftovers(out.parent().unwrap()).is_empty());

    // A target that is not a report is never replaced.
    let foreign = tmp.path().join("foreign");
    fs::create_dir(&foreign).unwrap();
    fs::write(foreign.join("notes.txt"), "mine").unwrap();
    assert!(build_report(&load(&small), &options(&foreign, None)).is_err());
    assert_eq!(
        fs::read_to_string(foreign.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(leftovers(tmp.path()).is_empty());
}

/// An experiment with one small slice (5 x 5 cells) named `name`, sweep `sweep`, on `robot`.
fn micro_experiment(name: &str, sweep: &str, robot: &str, range: &str, resolution: &str) -> String {
    format!(
        r#"
name = "{name}"
robot = "{robot}"

[[sweep]]
name = "{sweep}"
region = {{ type = "slice", origin = [0.0, 0.0, 0.4], u_axis = [1.0, 0.0, 0.0], v_axis = [0.0, 1.0, 0.0], u_range = {range}, v_range = {range}, resolution = {resolution} }}
orientations = {{ type = "fixed", rotation_vector = [0.0, 3.141592653589793, 0.0] }}
"#
    )
}

/// Sets `row` of the UInt32 column `column` of a Parquet file to `value`, keeping the rest.
fn tamper(path: &Path, column: &str, row: usize, value: u32) {
    use polars::prelude::{Column, ParquetReader, ParquetWriter, SerReader};
    let mut df = ParquetReader::new(fs::File::open(path).unwrap())
        .finish()
        .unwrap();
    let mut v: Vec<Option<u32>> = df.column(column).unwrap().u32().unwrap().iter().collect();
    v[row] = Some(value);
    df.with_column(Column::new(column.into(), v)).unwrap();
    ParquetWriter::new(fs::File::create(path).unwrap())
        .finish(&mut df)
        .unwrap();
}

#[test]
fn tampered_stored_results_give_errors_naming_file_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    write_set(tmp.path());
    fs::write(
        tmp.path().join("micro.toml"),
        micro_experiment("micro", "z0.4", "ur5e", "[-0.8, 0.8]", "0.4"),
    )
    .unwrap();
    let set_path = tmp.path().join("micro-set.toml");
    fs::write(
        &set_path,
        "name = \"micro\"\ntitle = \"Micro\"\nexperiments = [\"poses.toml\", \"micro.toml\"]\n",
    )
    .unwrap();
    let set = load(&set_path);
    let good = tmp.path().join("good");
    build_report(&set, &options(&good, None)).unwrap();

    let cases = [
        (
            "paper-poses/table2.parquet",
            "alg1_slot",
            9,
            "not an IK slot",
        ),
        (
            "paper-poses/table2.parquet",
            "alg2_slot",
            200,
            "not an IK slot",
        ),
        (
            "paper-poses/table2.parquet",
            "valid_count",
            9,
            "not a solution count",
        ),
        ("micro/z0.4.parquet", "alg1_slot", 8, "not an IK slot"),
        ("micro/z0.4.parquet", "grid_i", 999, "not a grid index"),
        (
            "micro/z0.4.parquet",
            "orientation_id",
            1,
            "not an orientation",
        ),
        // Cell (0, 0) given twice: the map would silently lose one cell.
        ("micro/z0.4.parquet", "grid_i", 0, "repeats a cell"),
    ];
    for (k, (file, column, value, needle)) in cases.into_iter().enumerate() {
        let data = tmp.path().join(format!("tampered-{k}"));
        copy_tree(&good.join("data"), &data);
        // Row 1: for grid_i = 0 it duplicates row 0's cell (0, 0).
        tamper(&data.join(file), column, 1, value);
        let out = tmp.path().join(format!("out-{k}"));
        let err = build_report(&set, &options(&out, Some(data)))
            .unwrap_err()
            .to_string();
        let name = Path::new(file).file_name().unwrap().to_str().unwrap();
        for n in [name, column, &value.to_string(), needle] {
            assert!(
                err.contains(n),
                "{file} {column}={value}: `{err}` lacks {n}"
            );
        }
        assert!(!out.exists(), "{}", out.display());
        assert!(leftovers(tmp.path()).is_empty());
    }
}

#[test]
fn ranges_too_large_to_plot_fail_when_the_set_is_loaded() {
    let tmp = tempfile::tempdir().unwrap();
    fs::write(
        tmp.path().join("huge.toml"),
        micro_experiment("huge", "s", "ur5e", "[-8.9e307, 8.9e307]", "1e307"),
    )
    .unwrap();
    fs::write(
        tmp.path().join("micro.toml"),
        micro_experiment("micro", "z0.4", "ur5e", "[-0.8, 0.8]", "0.4"),
    )
    .unwrap();
    let set = tmp.path().join("s.toml");
    fs::write(
        &set,
        "name = \"hs\"\ntitle = \"T\"\nexperiments = [\"huge.toml\"]\n",
    )
    .unwrap();
    let err = load_set(&SetSource::File(set.clone()), &preset_robot)
        .unwrap_err()
        .to_string();
    for n in ["huge.toml", "sweep s", "cannot be drawn", "x cell edges"] {
        assert!(err.contains(n), "`{err}` lacks {n}");
    }
    for range in ["[-1e308, 1e308]", "[-500.0, 0.0]", "[0.0, 1e20]"] {
        fs::write(
            &set,
            format!(
                "name = \"m\"\ntitle = \"T\"\nexperiments = [\"micro.toml\"]\n[maps]\n\
                 margin_log10_range = {range}\n"
            ),
        )
        .unwrap();
        let err = load_set(&SetSource::File(set.clone()), &preset_robot)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("s.toml") && err.contains("margin_log10_range") && err.contains("400"),
            "{range}: {err}"
        );
    }
    fs::write(
        &set,
        "name = \"m\"\ntitle = \"T\"\nexperiments = [\"micro.toml\"]\n[maps]\n\
         margin_log10_range = [-12.0, 0.0]\n",
    )
    .unwrap();
    assert_eq!(load(&set).maps.margin_log10_range, Some((-12.0, 0.0)));
}

#[test]
fn map_names_of_different_experiments_and_sweeps_never_collide() {
    let tmp = tempfile::tempdir().unwrap();
    let range = "[-0.8, 0.8]";
    fs::write(
        tmp.path().join("ca.toml"),
        micro_experiment("a", "b-c", "ur5e", range, "0.4"),
    )
    .unwrap();
    fs::write(
        tmp.path().join("cb.toml"),
        micro_experiment("a-b", "c", "ur10e", range, "0.4"),
    )
    .unwrap();
    fs::write(
        tmp.path().join("cc.toml"),
        micro_experiment("A", "B-c", "ur10e", range, "0.4"),
    )
    .unwrap();
    let set = tmp.path().join("col.toml");
    for pair in ["\"ca.toml\", \"cb.toml\"", "\"ca.toml\", \"cc.toml\""] {
        fs::write(
            &set,
            format!("name = \"col\"\ntitle = \"T\"\nexperiments = [{pair}]\n"),
        )
        .unwrap();
        let err = load_set(&SetSource::File(set.clone()), &preset_robot)
            .unwrap_err()
            .to_string();
        for n in ["col.toml", "ca.toml", "a-b-c-<map>.png", "rename"] {
            assert!(
                err.to_lowercase().contains(&n.to_lowercase()),
                "{pair}: `{err}` lacks {n}"
            );
        }
    }
    // Distinct names keep today's file names.
    fs::write(
        tmp.path().join("cb.toml"),
        micro_experiment("a-b", "d", "ur10e", range, "0.4"),
    )
    .unwrap();
    fs::write(
        &set,
        "name = \"col\"\ntitle = \"T\"\nexperiments = [\"ca.toml\", \"cb.toml\"]\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let outcome = build_report(&load(&set), &options(&out, None)).unwrap();
    for f in [
        "a-b-c-margin.png",
        "a-b-d-margin.png",
        "a-b-c-solutions.svg",
    ] {
        assert!(out.join(f).is_file(), "{f}");
        assert_eq!(
            outcome
                .manifest
                .files
                .iter()
                .filter(|e| e.path == f)
                .count(),
            1,
            "{f}"
        );
    }
}

#[test]
fn stored_results_of_another_experiment_text_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    write_set(tmp.path());
    let micro = micro_experiment("micro", "z0.4", "ur5e", "[-0.8, 0.8]", "0.4");
    fs::write(tmp.path().join("micro.toml"), &micro).unwrap();
    let set_path = tmp.path().join("micro-set.toml");
    fs::write(
        &set_path,
        "name = \"micro\"\ntitle = \"Micro\"\nexperiments = [\"poses.toml\", \"micro.toml\"]\n",
    )
    .unwrap();
    let good = tmp.path().join("good");
    build_report(&load(&set_path), &options(&good, None)).unwrap();

    // The stored copy edited after the run.
    let edited = tmp.path().join("edited");
    copy_tree(&good.join("data"), &edited);
    let stored = edited.join("micro").join("experiment.toml");
    fs::write(&stored, format!("{micro}# edited\n")).unwrap();
    let out = tmp.path().join("out-edited");
    let err = build_report(&load(&set_path), &options(&out, Some(edited)))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("experiment.toml") && err.contains("changed after the run"),
        "{err}"
    );
    assert!(!out.exists());

    // The set's file changed since the results were computed (here: another robot).
    fs::write(
        tmp.path().join("micro.toml"),
        micro_experiment("micro", "z0.4", "ur10e", "[-0.8, 0.8]", "0.4"),
    )
    .unwrap();
    let out = tmp.path().join("out-other");
    let err = build_report(&load(&set_path), &options(&out, Some(good.join("data"))))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("another text of experiment micro") && err.contains("micro.toml"),
        "{err}"
    );
    assert!(!out.exists());
    assert!(leftovers(tmp.path()).is_empty());
}
