//! Every plot kind from synthetic data: valid, non-blank PNGs of the expected size whose text is
//! really drawn, SVGs with the title in a `<text>` element, and clear errors on bad data.

mod common;

use std::fs::File;
use std::path::Path;

use urkin_report::*;

/// Decoded RGB(A) image.
struct Image {
    width: u32,
    height: u32,
    channels: usize,
    data: Vec<u8>,
}

impl Image {
    fn load(path: &Path) -> Image {
        let file = File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut reader = png::Decoder::new(file)
            .read_info()
            .unwrap_or_else(|e| panic!("{} does not decode: {e}", path.display()));
        let mut data = vec![0; reader.output_buffer_size()];
        let info = reader
            .next_frame(&mut data)
            .unwrap_or_else(|e| panic!("{} does not decode: {e}", path.display()));
        data.truncate(info.buffer_size());
        let channels = match info.color_type {
            png::ColorType::Rgb => 3,
            png::ColorType::Rgba => 4,
            other => panic!("{}: unexpected colour type {other:?}", path.display()),
        };
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        Image {
            width: info.width,
            height: info.height,
            channels,
            data,
        }
    }

    fn pixel(&self, x: u32, y: u32) -> (u8, u8, u8) {
        let i = (y as usize * self.width as usize + x as usize) * self.channels;
        (self.data[i], self.data[i + 1], self.data[i + 2])
    }

    /// Pixels in rows `y0..y1` darker than mid-grey (text is drawn near-black).
    fn dark_pixels(&self, y0: u32, y1: u32) -> usize {
        let mut n = 0;
        for y in y0..y1.min(self.height) {
            for x in 0..self.width {
                let (r, g, b) = self.pixel(x, y);
                if (r as u32 + g as u32 + b as u32) < 3 * 100 {
                    n += 1;
                }
            }
        }
        n
    }

    fn non_white_fraction(&self) -> f64 {
        let n = (0..self.height)
            .flat_map(|y| (0..self.width).map(move |x| (x, y)))
            .filter(|&(x, y)| self.pixel(x, y) != (255, 255, 255))
            .count();
        n as f64 / (self.width as f64 * self.height as f64)
    }

    fn distinct_colours(&self) -> usize {
        let mut set = std::collections::HashSet::new();
        for y in (0..self.height).step_by(3) {
            for x in (0..self.width).step_by(3) {
                set.insert(self.pixel(x, y));
            }
        }
        set.len()
    }
}

fn expected_size(stem: &str) -> (u32, u32) {
    match stem {
        "family" | "detj" | "solutions" => (960, 720),
        "rate" | "jumps" => (960, 640),
        "position" => (1200, 48 + 34 + 3 * 270),
        "tcp" => (1200, 640),
        other => panic!("unexpected plot {other}"),
    }
}

const TITLE: &str = "Title Under Test";

#[test]
fn every_plot_kind_writes_a_valid_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let plots = common::all_plots(dir.path(), TITLE).unwrap();
    assert_eq!(plots.len(), 7);
    for (kind, files) in &plots {
        let stem = files.png.strip_suffix(".png").unwrap();
        assert_eq!(files.svg, format!("{stem}.svg"), "{kind}");
        let img = Image::load(&dir.path().join(&files.png));
        assert_eq!((img.width, img.height), expected_size(stem), "{kind}");
        let frac = img.non_white_fraction();
        assert!(frac > 0.02, "{kind}: only {frac} of the PNG is not white");
        assert!(img.distinct_colours() > 4, "{kind}: PNG looks blank");

        let svg = std::fs::read_to_string(dir.path().join(&files.svg)).unwrap();
        assert!(svg.trim_start().starts_with("<svg"), "{kind}: not an SVG");
        assert!(svg.trim_end().ends_with("</svg>"), "{kind}: SVG truncated");
        assert!(svg.contains("<text"), "{kind}: SVG has no text");
        assert!(svg.contains(TITLE), "{kind}: SVG lacks the title");
        assert!(
            svg.contains("sans-serif"),
            "{kind}: SVG text has no font family"
        );
    }
}

#[test]
fn text_is_really_drawn_with_the_embedded_font() {
    let blank = tempfile::tempdir().unwrap();
    let titled = tempfile::tempdir().unwrap();
    let a = common::all_plots(blank.path(), "").unwrap();
    let b = common::all_plots(titled.path(), TITLE).unwrap();
    for ((kind, fa), (_, fb)) in a.iter().zip(&b) {
        let ia = Image::load(&blank.path().join(&fa.png));
        let ib = Image::load(&titled.path().join(&fb.png));
        // The title strip is the top 48 rows.
        let (da, db) = (ia.dark_pixels(0, 44), ib.dark_pixels(0, 44));
        assert_eq!(da, 0, "{kind}: title strip is not empty without a title");
        assert!(db > 150, "{kind}: title drawn with only {db} dark pixels");
        // Axis labels and ticks are drawn in both (text below the title strip).
        assert!(ia.dark_pixels(48, ia.height) > 300, "{kind}: no axis text");
    }
}

#[test]
fn axis_labels_are_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let series = common::rate_series();
    let opts = LineChartOptions::default();
    let with = line_chart(
        dir.path(),
        "with",
        &Labels::new("t", "a long x label (m)", "y (m)"),
        &series,
        &opts,
    )
    .unwrap();
    let without = line_chart(
        dir.path(),
        "without",
        &Labels::new("t", "", "y (m)"),
        &series,
        &opts,
    )
    .unwrap();
    let iw = Image::load(&dir.path().join(&with.png));
    let io = Image::load(&dir.path().join(&without.png));
    // The x axis description sits in the bottom 30 rows.
    let (h0, h1) = (iw.height - 30, iw.height);
    assert!(iw.dark_pixels(h0, h1) > 100);
    assert_eq!(io.dark_pixels(h0, h1), 0);
}

#[test]
fn nan_cells_become_no_data() {
    let dir = tempfile::tempdir().unwrap();
    let mut grid = common::family_grid(11);
    grid.values[60] = FamilyCell::Reachable {
        family: Family::Elbow,
        margin: f64::NAN,
    };
    let files = family_map(
        dir.path(),
        "nan",
        &Labels::new("NaN", "x (m)", "y (m)"),
        &grid,
        &FamilyMapOptions::default(),
    )
    .unwrap();
    let svg = std::fs::read_to_string(dir.path().join(files.svg)).unwrap();
    assert!(svg.contains("no data"));
    let mut det = common::det_grid(11);
    det.values[60] = Some(f64::NAN);
    det.values[61] = Some(f64::NEG_INFINITY);
    scalar_heatmap(
        dir.path(),
        "nan2",
        &Labels::new("NaN", "x (m)", "y (m)"),
        &det,
        &HeatmapOptions::default(),
    )
    .unwrap();
}

fn assert_err(r: Result<PlotFiles>, stem: &str, needle: &str) {
    match r {
        Ok(f) => panic!("{stem}: expected an error, got {f:?}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(stem), "`{msg}` does not name `{stem}`");
            assert!(msg.contains(needle), "`{msg}` does not mention `{needle}`");
        }
    }
}

#[test]
fn bad_data_gives_clear_errors_and_no_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let l = Labels::new("t", "x (m)", "y (m)");
    let empty: Grid2<Option<f64>> = Grid2 {
        xs: vec![],
        ys: vec![],
        values: vec![],
    };
    assert_err(
        scalar_heatmap(d, "empty", &l, &empty, &HeatmapOptions::default()),
        "empty",
        "at least 2",
    );
    let mut g = common::det_grid(5);
    g.values.pop();
    assert_err(
        scalar_heatmap(d, "short", &l, &g, &HeatmapOptions::default()),
        "short",
        "values",
    );
    let mut g = common::det_grid(5);
    g.xs[2] = f64::NAN;
    assert_err(
        scalar_heatmap(d, "nanx", &l, &g, &HeatmapOptions::default()),
        "nanx",
        "non-finite",
    );
    assert_err(
        discrete_heatmap(
            d,
            "cat",
            &l,
            &common::count_grid(5),
            &common::count_categories()[..2],
            "",
            true,
        ),
        "cat",
        "out of range",
    );
    assert_err(
        line_chart(d, "nolines", &l, &[], &LineChartOptions::default()),
        "nolines",
        "no series",
    );
    assert_err(
        line_chart(
            d,
            "logneg",
            &l,
            &[Series::new("s", vec![(0.0, 1.0), (-1.0, 2.0)])],
            &LineChartOptions {
                log_x: true,
                ..Default::default()
            },
        ),
        "logneg",
        "x > 0",
    );
    assert_err(
        grouped_histogram(
            d,
            "bins",
            &l,
            &[1.0, 1.0],
            &common::jump_samples(),
            &HistogramOptions::default(),
        ),
        "bins",
        "increasing",
    );
    assert_err(
        grouped_histogram(
            d,
            "nosamples",
            &l,
            &[0.0, 1.0],
            &[],
            &HistogramOptions::default(),
        ),
        "nosamples",
        "no samples",
    );
    let (t, mut joints) = common::joint_data();
    joints[3].values.pop();
    assert_err(
        joint_panels(d, "joints", &l, &t, &joints),
        "joints",
        "values for",
    );
    assert_err(
        joint_panels(d, "nojoints", &l, &t, &[]),
        "nojoints",
        "1 to 12",
    );
    let mut pts = common::tcp_points();
    pts[7][2] = f64::INFINITY;
    assert_err(
        tcp_path(d, "tcpnan", "t", "base", &pts),
        "tcpnan",
        "point 7",
    );
    assert_err(
        tcp_path(d, "tcpempty", "t", "base", &[]),
        "tcpempty",
        "no TCP",
    );
    assert_err(
        tcp_path(d, "../escape", "t", "base", &common::tcp_points()),
        "../escape",
        "file stem",
    );
    let left: Vec<_> = std::fs::read_dir(d).unwrap().collect();
    assert!(left.is_empty(), "bad data left files behind: {left:?}");
}

/// Runs `f` on its own thread and fails the test if it does not return within a minute: a
/// hang in plotters (its tick computation never returns on an axis of infinite span) becomes
/// a test failure instead of a stuck test run.
fn within_a_minute<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(std::time::Duration::from_secs(60))
        .unwrap_or_else(|_| panic!("{what}: did not return within a minute (hang) or panicked"))
}

#[test]
fn ranges_too_large_to_draw_give_errors_not_hangs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_path_buf();
    let l = Labels::new("t", "x (m)", "y (m)");
    type Case = (
        &'static str,
        &'static str,
        Box<dyn FnOnce(&Path) -> Result<PlotFiles> + Send>,
    );
    let cases: Vec<Case> = vec![
        (
            "heat-range",
            "range",
            Box::new(move |d| {
                let opts = HeatmapOptions {
                    range: Some((-1e308, 1e308)),
                    ..Default::default()
                };
                scalar_heatmap(d, "heat-range", &l, &common::det_grid(5), &opts)
            }),
        ),
        (
            "heat-values",
            "colour range",
            Box::new(|d| {
                let mut g = common::det_grid(5);
                g.values[0] = Some(-1e308);
                g.values[1] = Some(1e308);
                let l = Labels::new("t", "x", "y");
                scalar_heatmap(d, "heat-values", &l, &g, &HeatmapOptions::default())
            }),
        ),
        (
            "family-range",
            "range",
            Box::new(|d| {
                let opts = FamilyMapOptions {
                    log10_range: Some((-1e308, 1e308)),
                    ..Default::default()
                };
                let l = Labels::new("t", "x", "y");
                family_map(d, "family-range", &l, &common::family_grid(5), &opts)
            }),
        ),
        (
            // Finite centres whose cell edges overflow (the audit's slice of +-8.9e307).
            "huge-cells",
            "x cell edges",
            Box::new(|d| {
                let g = Grid2::from_fn(vec![-8.9e307, 0.0, 8.9e307], vec![0.0, 1.0], |_, _| {
                    Some(1usize)
                });
                let l = Labels::new("t", "x", "y");
                discrete_heatmap(
                    d,
                    "huge-cells",
                    &l,
                    &g,
                    &common::count_categories(),
                    "",
                    true,
                )
            }),
        ),
        (
            "lines-huge",
            "y axis",
            Box::new(|d| {
                let s = [Series::new("s", vec![(0.0, -1e308), (1.0, 1e308)])];
                let l = Labels::new("t", "x", "y");
                line_chart(d, "lines-huge", &l, &s, &LineChartOptions::default())
            }),
        ),
        (
            "bins-huge",
            "bin edges",
            Box::new(|d| {
                let l = Labels::new("t", "x", "y");
                grouped_histogram(
                    d,
                    "bins-huge",
                    &l,
                    &[-1e308, 0.0, 1e308],
                    &common::jump_samples(),
                    &HistogramOptions::default(),
                )
            }),
        ),
        (
            "tcp-huge",
            "axis",
            Box::new(|d| {
                let pts = [[-1e308, 0.0, 0.0], [1e308, 1.0, 1.0]];
                tcp_path(d, "tcp-huge", "t", "base", &pts)
            }),
        ),
        (
            "joints-huge",
            "value axis",
            Box::new(|d| {
                let (t, mut joints) = common::joint_data();
                joints[0].values[0] = -1e308;
                joints[0].values[1] = 1e308;
                let l = Labels::new("t", "x", "y");
                joint_panels(d, "joints-huge", &l, &t, &joints)
            }),
        ),
    ];
    for (stem, needle, f) in cases {
        let d2 = d.clone();
        let r = within_a_minute(stem, move || f(&d2));
        assert_err(r, stem, needle);
    }
    let left: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
    assert!(left.is_empty(), "bad data left files behind: {left:?}");
    // Large but drawable values still draw.
    let s = [Series::new("s", vec![(0.0, -1e12), (1.0, 1e12)])];
    line_chart(
        &d,
        "lines-big",
        &Labels::new("t", "x", "y"),
        &s,
        &LineChartOptions::default(),
    )
    .unwrap();
}
