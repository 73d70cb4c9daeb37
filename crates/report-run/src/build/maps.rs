//! Workspace maps of every slice sweep (a Cartesian region one cell thick): the nearest
//! singularity family and its margin, log10 |det J|, the number of valid IK solutions, and
//! Algorithm 1 vs 2 agreement; read back from the sweep's Parquet file.

use std::path::Path;

use nalgebra::Vector3;
use urkin_analysis::schema::{Alg, SweepColumn};
use urkin_analysis::{CartesianGrid, Region};
use urkin_kinematics::SLOT_COUNT;

use super::data::{Frame, read_sweep};
use super::{Ctx, ExperimentData, stem_part};
use urkin_report::error::{ReportError, Result};
use urkin_report::grid::Grid2;
use urkin_report::plots::discrete::{Category, discrete_heatmap};
use urkin_report::plots::family_map::{Family, FamilyCell, FamilyMapOptions, family_map};
use urkin_report::plots::heatmap::{HeatmapOptions, scalar_heatmap};
use urkin_report::style::{Labels, PlotFiles, Rgb};

/// Legend text of cells where q1 has no real solution.
pub const UNREACHABLE: &str = "unreachable: q1 not real";
/// Legend text of cells where q1 is real but no slot is valid.
pub const NO_SOLUTION: &str = "unreachable: no valid solution";

/// One cell of a slice.
#[derive(Debug, Clone, Default)]
pub(crate) struct Cell {
    pub reachable: bool,
    pub valid: u32,
    pub min_margin: Option<f64>,
    pub family: String,
    pub alg1: Option<u32>,
    pub alg2: Option<u32>,
    pub agree: bool,
    pub det: Option<f64>,
}

/// A slice sweep read back: cell centres in world coordinates and one [`Cell`] each.
#[derive(Debug, Clone)]
pub(crate) struct Slice {
    pub sweep: String,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub x_label: String,
    pub y_label: String,
    /// `z = 0.05 m`, `y = 0 m, through the base axis`, ...
    pub plane: String,
    /// The orientation used, in words.
    pub orientation: String,
    /// A short tag of the orientation for titles, e.g. `tool down`.
    pub tag: String,
    pub cells: Vec<Cell>,
}

impl Slice {
    fn grid<T>(&self, f: impl Fn(&Cell) -> T) -> Grid2<T> {
        Grid2 {
            xs: self.xs.clone(),
            ys: self.ys.clone(),
            values: self.cells.iter().map(f).collect(),
        }
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// `Some(k)` when `a` is the k-th unit vector.
fn unit_axis(a: &Vector3<f64>) -> Option<usize> {
    (0..3).find(|&k| (a - Vector3::ith(k, 1.0)).norm() < 1e-9)
}

fn fmt_m(v: f64) -> String {
    let v = if v.abs() < 5e-13 { 0.0 } else { v };
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// The slices of an experiment: its Cartesian sweeps one cell thick.
fn slice_sweeps(
    e: &urkin_analysis::Experiment,
) -> Vec<(usize, &CartesianGrid, &urkin_analysis::Orientations)> {
    e.sweeps
        .iter()
        .enumerate()
        .filter_map(|(i, s)| match &s.region {
            Region::Cartesian { grid, orientations }
                if grid.counts[2] == 1 && grid.counts[0] >= 2 && grid.counts[1] >= 2 =>
            {
                Some((i, grid, orientations))
            }
            _ => None,
        })
        .collect()
}

/// Reads slice sweep `index` of `e` (orientation 0 only).
pub(crate) fn read_slice(
    e: &ExperimentData,
    index: usize,
    grid: &CartesianGrid,
    orientations: &urkin_analysis::Orientations,
) -> Result<Slice> {
    let record = &e.manifest.sweeps[index];
    let mut cols: Vec<String> = [
        SweepColumn::OrientationId,
        SweepColumn::Grid(0),
        SweepColumn::Grid(1),
        SweepColumn::Reachable,
        SweepColumn::ValidCount,
        SweepColumn::MinMargin,
        SweepColumn::MinMarginFamily,
        SweepColumn::Slot(Alg::One),
        SweepColumn::Slot(Alg::Two),
        SweepColumn::Agree,
    ]
    .map(SweepColumn::name)
    .to_vec();
    cols.extend((0..SLOT_COUNT).map(|s| SweepColumn::Det(s).name()));
    let (df, path) = read_sweep(&e.dir, record, &cols)?;
    let f = Frame {
        frame: &df,
        file: &path,
    };
    let (nx, ny) = (grid.counts[0] as usize, grid.counts[1] as usize);
    // Every cell of orientation 0 is one row, so a grid larger than the file (a stored
    // experiment.toml that does not match its results) is refused before allocating it.
    let n_cells = nx
        .checked_mul(ny)
        .filter(|&n| n <= df.height())
        .ok_or_else(|| ReportError::Input {
            file: path.display().to_string(),
            reason: format!(
                "sweep {}: the experiment's {nx} x {ny} grid does not fit the file's {} rows",
                record.sweep,
                df.height()
            ),
        })?;
    let n_orientations = u64::from(orientations.len());
    // Stored values are checked before they index anything (see `Frame::u32_at_most`).
    let below = |n: u64| u32::try_from(n.saturating_sub(1)).unwrap_or(u32::MAX);
    let orientation = f.u32_at_most(
        &SweepColumn::OrientationId.name(),
        below(n_orientations),
        "is not an orientation of the sweep",
    )?;
    let gi = f.u32_at_most(
        &SweepColumn::Grid(0).name(),
        below(nx as u64),
        "is not a grid index of the slice",
    )?;
    let gj = f.u32_at_most(
        &SweepColumn::Grid(1).name(),
        below(ny as u64),
        "is not a grid index of the slice",
    )?;
    let reachable = f.bool(&SweepColumn::Reachable.name())?;
    let valid = f.u32_at_most(
        &SweepColumn::ValidCount.name(),
        SLOT_COUNT as u32,
        "is not a solution count",
    )?;
    let margin = f.f64(&SweepColumn::MinMargin.name())?;
    let family = f.str(&SweepColumn::MinMarginFamily.name())?;
    if let Some(row) = family
        .iter()
        .position(|s| !s.is_empty() && family_of(s).is_none())
    {
        return Err(f.bad_value(
            &SweepColumn::MinMarginFamily.name(),
            row,
            format!("{:?}", family[row]),
            "is not a singularity family (wrist, elbow, shoulder)",
        ));
    }
    let alg1 = f.slot(&SweepColumn::Slot(Alg::One).name())?;
    let alg2 = f.slot(&SweepColumn::Slot(Alg::Two).name())?;
    let agree = f.bool(&SweepColumn::Agree.name())?;
    let dets: Vec<Vec<Option<f64>>> = (0..SLOT_COUNT)
        .map(|s| f.f64(&SweepColumn::Det(s).name()))
        .collect::<Result<_>>()?;
    let mut cells = vec![Cell::default(); n_cells];
    // Which cells have a row: a missing or repeated cell would silently draw a wrong map.
    let mut seen = vec![false; n_cells];
    for r in 0..df.height() {
        if orientation[r] != Some(0) {
            continue;
        }
        let (Some(i), Some(j)) = (gi[r], gj[r]) else {
            return Err(f.bad_value(
                &SweepColumn::Grid(usize::from(gi[r].is_some())).name(),
                r,
                "null",
                "is not a grid index of the slice",
            ));
        };
        let (i, j) = (i as usize, j as usize);
        if std::mem::replace(&mut seen[j * nx + i], true) {
            return Err(f.bad_value(
                &format!(
                    "{}/{}",
                    SweepColumn::Grid(0).name(),
                    SweepColumn::Grid(1).name()
                ),
                r,
                format!("({i}, {j})"),
                "repeats a cell of orientation 0",
            ));
        }
        cells[j * nx + i] = Cell {
            reachable: reachable[r],
            valid: valid[r].unwrap_or(0),
            min_margin: margin[r],
            family: family[r].clone(),
            alg1: alg1[r],
            alg2: alg2[r],
            agree: agree[r],
            det: alg1[r].and_then(|s| dets.get(s as usize).and_then(|d| d[r])),
        };
    }
    if let Some(k) = seen.iter().position(|s| !s) {
        return Err(ReportError::Input {
            file: path.display().to_string(),
            reason: format!(
                "sweep {}: no row for cell ({}, {}) of orientation 0; the stored results are \
                 incomplete",
                record.sweep,
                k % nx,
                k / nx
            ),
        });
    }
    let (xs, x_label) = slice_axis(grid, 0);
    let (ys, y_label) = slice_axis(grid, 1);
    let normal = grid.axes[2];
    let offset = normal.dot(&grid.origin);
    let plane = match unit_axis(&normal).or_else(|| unit_axis(&-normal)) {
        Some(k) => {
            let mut p = format!("{} = {} m", AXES[k], fmt_m(grid.origin[k]));
            if k != 2 && offset.abs() < 1e-9 {
                p.push_str(", through the base axis");
            }
            p
        }
        None => format!(
            "plane with normal [{}, {}, {}] at {} m",
            fmt_m(normal[0]),
            fmt_m(normal[1]),
            fmt_m(normal[2]),
            fmt_m(offset)
        ),
    };
    let tag = match orientations {
        urkin_analysis::Orientations::List(list) if list.len() == 1 => {
            let z = list[0] * Vector3::z();
            let dirs = [
                (Vector3::x(), "tool along +x"),
                (-Vector3::x(), "tool along -x"),
                (Vector3::y(), "tool along +y"),
                (-Vector3::y(), "tool along -y"),
                (Vector3::z(), "tool up"),
                (-Vector3::z(), "tool down"),
            ];
            dirs.iter()
                .find(|(d, _)| (z - d).norm() < 1e-6)
                .map_or("fixed orientation", |(_, t)| *t)
                .to_string()
        }
        _ => "orientation 0".to_string(),
    };
    let orientation = match orientations {
        urkin_analysis::Orientations::List(list) => {
            let q = list[0];
            let rv = q.scaled_axis();
            let z = q * Vector3::z();
            let mut s = format!(
                "TCP rotation vector [{}, {}, {}]",
                fmt_m(rv[0]),
                fmt_m(rv[1]),
                fmt_m(rv[2])
            );
            if z[2] < -1.0 + 1e-9 {
                s.push_str(" (tool z axis pointing down)");
            }
            if list.len() > 1 {
                s.push_str(&format!("; orientation 0 of {}", list.len()));
            }
            s
        }
        urkin_analysis::Orientations::Random { count, seed } => {
            format!("random orientation 0 of {count} (seed {seed})")
        }
    };
    Ok(Slice {
        sweep: e.experiment.sweeps[index].name.clone(),
        xs,
        ys,
        x_label,
        y_label,
        plane,
        orientation,
        tag,
        cells,
    })
}

/// The cell centres along axis `a` of a slice and the axis label: world coordinates where the
/// axis is a coordinate axis, else the coordinate along it.
fn slice_axis(grid: &CartesianGrid, a: usize) -> (Vec<f64>, String) {
    let n = grid.counts[a] as usize;
    let local: Vec<f64> = (0..n)
        .map(|k| grid.ranges[a][0] + k as f64 * grid.step)
        .collect();
    match unit_axis(&grid.axes[a]) {
        Some(k) => (
            local.iter().map(|v| v + grid.origin[k]).collect(),
            format!("{} (m)", AXES[k]),
        ),
        None => (
            local,
            format!(
                "u along [{}, {}, {}] (m)",
                fmt_m(grid.axes[a][0]),
                fmt_m(grid.axes[a][1]),
                fmt_m(grid.axes[a][2])
            ),
        ),
    }
}

/// Checks that every slice of `e` can be drawn as a map (finite, drawable axes; see
/// `urkin_report`'s axis checks), so that a set with an absurd slice (e.g. ranges of +-1e308)
/// fails when it is loaded, naming the sweep, instead of after running the experiment.
pub(crate) fn check_slices(e: &urkin_analysis::Experiment) -> std::result::Result<(), String> {
    for (i, grid, _) in slice_sweeps(e) {
        let (xs, _) = slice_axis(grid, 0);
        let (ys, _) = slice_axis(grid, 1);
        let values = vec![(); xs.len() * ys.len()];
        Grid2 { xs, ys, values }.check("").map_err(|err| {
            let reason = match err {
                ReportError::InvalidData { reason, .. } => reason,
                other => other.to_string(),
            };
            format!(
                "sweep {}: the slice cannot be drawn as a map ({reason}); give ranges and a \
                 resolution of a size a robot's workspace can have",
                e.sweeps[i].name
            )
        })?;
    }
    Ok(())
}

/// Checks that no two slices of `experiments` (`(file, experiment)`) get the same map file
/// names (`<experiment>-<sweep>-<map>`, compared ignoring case as macOS and Windows do), e.g.
/// experiment `a` with sweep `b-c` and experiment `a-b` with sweep `c`; the error names both.
/// The names themselves are kept as they are, so existing reports do not change;
/// [`urkin_report::ReportWriter::commit`] refuses any other file written twice.
pub(crate) fn check_stem_collisions<'a>(
    experiments: impl IntoIterator<Item = (&'a str, &'a urkin_analysis::Experiment)>,
) -> std::result::Result<(), String> {
    let mut seen: std::collections::HashMap<String, (&str, &str, &str)> =
        std::collections::HashMap::new();
    for (file, e) in experiments {
        for (i, _, _) in slice_sweeps(e) {
            let sweep = &e.sweeps[i].name;
            let prefix = format!("{}-{}", stem_part(&e.name), stem_part(sweep));
            if let Some((f0, e0, s0)) = seen.insert(prefix.to_lowercase(), (file, &e.name, sweep)) {
                return Err(format!(
                    "the maps of sweep {s0:?} of experiment {e0:?} ({f0}) and of sweep {sweep:?} \
                     of experiment {:?} ({file}) would both be named {prefix}-<map>.png; rename \
                     an experiment or a sweep",
                    e.name
                ));
            }
        }
    }
    Ok(())
}

fn family_of(name: &str) -> Option<Family> {
    match name {
        "wrist" => Some(Family::Wrist),
        "elbow" => Some(Family::Elbow),
        "shoulder" => Some(Family::Shoulder),
        _ => None,
    }
}

/// Colour of "no valid solution" cells in the discrete maps.
const NONE_COLOUR: Rgb = Rgb(255, 255, 255);

/// The slices of every experiment, read once (the agreement section uses them too).
pub(crate) struct SliceSet<'a> {
    pub experiment: &'a ExperimentData,
    pub slices: Vec<Slice>,
}

/// Reads the slices of every experiment.
pub(crate) fn read_all(experiments: &[ExperimentData]) -> Result<Vec<SliceSet<'_>>> {
    let mut out = Vec::new();
    for e in experiments {
        let mut slices = Vec::new();
        for (i, grid, o) in slice_sweeps(&e.experiment) {
            slices.push(read_slice(e, i, grid, o)?);
        }
        if !slices.is_empty() {
            out.push(SliceSet {
                experiment: e,
                slices,
            });
        }
    }
    Ok(out)
}

/// Appends the singularity-map and solution-count sections.
pub(crate) fn section(ctx: &mut Ctx, sets: &[SliceSet]) -> Result<()> {
    if sets.is_empty() {
        return Ok(());
    }
    let maps = ctx.set.maps.clone();
    let range = maps.margin_log10_range.unwrap_or((-3.0, 0.0));
    ctx.doc.heading(2, "Singularity maps");
    ctx.doc.paragraph(format!(
        "Each map is one slice of the workspace, every cell one target pose (the position of \
         the cell centre with the sweep's fixed TCP orientation), solved for all eight IK \
         solutions. With the flange axis vertical (tool pointing down, no tool rotation) axis 6 \
         can never line up with the always horizontal axis 4, so s5 never vanishes and such \
         slices show no wrist singularity; slices with the tool horizontal show all three \
         families. The colour gives the nearest singularity over all valid solutions: hue \
         tells the family apart (wrist: s5 = 0; elbow: s3 = 0, arm stretched or folded; \
         shoulder: wrist centre on the base axis), lightness the margin on a log10 scale from \
         {} (dark, at the singularity) to {} (light, far). Light grey cells are unreachable \
         because q1 has no real solution (too close to the base axis); white cells have a real \
         q1 but no valid solution (out of reach or rejected).{}",
        range.0,
        range.1,
        match maps.near_singular {
            Some(t) => format!(" Crossed cells have a margin of at most {t}."),
            None => String::new(),
        }
    ));
    for set in sets {
        let e = set.experiment;
        ctx.doc.heading(
            3,
            format!("{} ({})", e.manifest.robot, e.manifest.experiment),
        );
        for s in &set.slices {
            let files = margin_map(ctx, e, s, range, maps.near_singular)?;
            ctx.doc.figure(
                format!(
                    "{}, slice {} ({}): nearest singularity family (hue) and log10 of its \
                     margin (lightness; dark = near-singular). {}.",
                    e.manifest.robot, s.sweep, s.plane, s.orientation
                ),
                &files,
            );
            let files = det_map(ctx, e, s)?;
            ctx.doc.figure(
                format!(
                    "{}, slice {} ({}): log10 |det J| (m^3) of Algorithm 1's choice; det J \
                     vanishes at every singularity, so the dark valleys trace the singular \
                     surfaces.",
                    e.manifest.robot, s.sweep, s.plane
                ),
                &files,
            );
        }
    }
    ctx.timer.stage("singularity maps");
    ctx.doc.heading(2, "Number of valid IK solutions");
    ctx.doc.paragraph(
        "The same slices, coloured by how many of the eight IK slots hold a valid solution \
         (a UR/TM-type arm has 8 in general position; pairs merge or vanish at singularities \
         and at the reach limits).",
    );
    for set in sets {
        let e = set.experiment;
        ctx.doc.heading(
            3,
            format!("{} ({})", e.manifest.robot, e.manifest.experiment),
        );
        for s in &set.slices {
            let files = count_map(ctx, e, s)?;
            ctx.doc.figure(
                format!(
                    "{}, slice {} ({}): number of valid IK solutions per cell.",
                    e.manifest.robot, s.sweep, s.plane
                ),
                &files,
            );
        }
    }
    ctx.timer.stage("solution-count maps");
    Ok(())
}

fn stem(e: &ExperimentData, s: &Slice, what: &str) -> String {
    format!(
        "{}-{}-{what}",
        stem_part(&e.manifest.experiment),
        stem_part(&s.sweep)
    )
}

fn labels(e: &ExperimentData, s: &Slice, what: &str) -> Labels {
    Labels::new(
        format!("{}: {what}, {}, {}", e.manifest.robot, s.plane, s.tag),
        s.x_label.clone(),
        s.y_label.clone(),
    )
}

/// The names of one kind of slice map.
struct MapKind {
    /// File stem suffix.
    stem: &'static str,
    /// What the title says is shown.
    title: &'static str,
    /// What the manifest calls the figure.
    description: &'static str,
}

const MARGIN: MapKind = MapKind {
    stem: "margin",
    title: "nearest singularity",
    description: "singularity family map",
};
const DET: MapKind = MapKind {
    stem: "detj",
    title: "log10 |det J|",
    description: "log10 |det J| map",
};
const COUNT: MapKind = MapKind {
    stem: "solutions",
    title: "valid IK solutions",
    description: "valid-solution count map",
};
const AGREEMENT_MAP: MapKind = MapKind {
    stem: "agreement",
    title: "Algorithm 1 vs 2",
    description: "Algorithm 1 vs 2 agreement map",
};

/// Draws one map of slice `s` with `draw(dir, stem, labels)` and records it in the manifest.
fn slice_map(
    ctx: &mut Ctx,
    e: &ExperimentData,
    s: &Slice,
    kind: &MapKind,
    draw: impl FnOnce(&Path, &str, &Labels) -> Result<PlotFiles>,
) -> Result<PlotFiles> {
    let files = draw(
        &ctx.dir(),
        &stem(e, s, kind.stem),
        &labels(e, s, kind.title),
    )?;
    ctx.writer.describe_plot(
        &files,
        &format!("{}, {} {}", kind.description, e.manifest.robot, s.sweep),
        Some(e.provenance.clone()),
    );
    Ok(files)
}

/// Draws a categorical map of slice `s`: `class` puts each cell into one of `all` (in legend
/// order), and only the categories that occur are drawn and listed.
fn category_map(
    ctx: &mut Ctx,
    e: &ExperimentData,
    s: &Slice,
    kind: &MapKind,
    legend_title: &str,
    all: Vec<Category>,
    class: impl Fn(&Cell) -> usize,
) -> Result<PlotFiles> {
    let mut present = vec![false; all.len()];
    for c in &s.cells {
        present[class(c)] = true;
    }
    let mut categories = Vec::new();
    let mut index = vec![usize::MAX; all.len()];
    for (k, category) in all.into_iter().enumerate() {
        if present[k] {
            index[k] = categories.len();
            categories.push(category);
        }
    }
    let grid = s.grid(|c| Some(index[class(c)]));
    slice_map(ctx, e, s, kind, |dir, stem, labels| {
        discrete_heatmap(dir, stem, labels, &grid, &categories, legend_title, true)
    })
}

fn margin_map(
    ctx: &mut Ctx,
    e: &ExperimentData,
    s: &Slice,
    range: (f64, f64),
    near: Option<f64>,
) -> Result<PlotFiles> {
    let grid = s.grid(|c| {
        if !c.reachable {
            return FamilyCell::Unreachable;
        }
        match (c.min_margin, family_of(&c.family)) {
            (Some(m), Some(family)) if c.valid > 0 => FamilyCell::Reachable { family, margin: m },
            _ => FamilyCell::Reachable {
                family: Family::Wrist,
                margin: f64::NAN,
            },
        }
    });
    let opts = FamilyMapOptions {
        colorbar_label: "log10 margin (-)".into(),
        log10_range: Some(range),
        near_singular: near,
        unreachable_label: UNREACHABLE.into(),
        no_data_label: NO_SOLUTION.into(),
        ..Default::default()
    };
    slice_map(ctx, e, s, &MARGIN, |dir, stem, labels| {
        family_map(dir, stem, labels, &grid, &opts)
    })
}

fn det_map(ctx: &mut Ctx, e: &ExperimentData, s: &Slice) -> Result<PlotFiles> {
    let grid = s.grid(|c| {
        if !c.reachable {
            None
        } else {
            Some(match c.det {
                Some(d) if c.valid > 0 => {
                    if d == 0.0 {
                        f64::NEG_INFINITY
                    } else {
                        d.abs().log10()
                    }
                }
                _ => f64::NAN,
            })
        }
    });
    let opts = HeatmapOptions {
        colorbar_label: "log10 |det J| (m^3)".into(),
        unreachable_label: UNREACHABLE.into(),
        no_data_label: NO_SOLUTION.into(),
        ..Default::default()
    };
    slice_map(ctx, e, s, &DET, |dir, stem, labels| {
        scalar_heatmap(dir, stem, labels, &grid, &opts)
    })
}

fn count_map(ctx: &mut Ctx, e: &ExperimentData, s: &Slice) -> Result<PlotFiles> {
    // Legend order: 8 down to 1 solution, then the two kinds of none.
    let mut all: Vec<Category> = (1..=8usize)
        .rev()
        .map(|k| {
            let label = if k == 1 {
                "1 solution".to_string()
            } else {
                format!("{k} solutions")
            };
            Category::new(label, Rgb::viridis(0.15 + 0.85 * (k as f64 - 1.0) / 7.0))
        })
        .collect();
    all.push(Category::new("0 (no valid solution)", NONE_COLOUR));
    all.push(Category::new("0 (q1 not real)", Rgb::UNREACHABLE));
    let class = |c: &Cell| match (c.reachable, c.valid.min(8) as usize) {
        (false, _) => 9,
        (true, 0) => 8,
        (true, k) => 8 - k,
    };
    category_map(ctx, e, s, &COUNT, "valid solutions", all, class)
}

/// Agreement categories of a cell: index into [`AGREEMENT`].
pub(crate) fn agreement_class(c: &Cell) -> usize {
    if !c.reachable {
        return 5;
    }
    match (c.alg1, c.alg2) {
        (Some(_), Some(_)) if c.agree => 0,
        (Some(_), Some(_)) => 1,
        (Some(_), None) => 2,
        (None, Some(_)) => 3,
        (None, None) => 4,
    }
}

/// Agreement map categories: label and colour.
pub(crate) const AGREEMENT: [(&str, Rgb); 6] = [
    ("same choice", Rgb(0, 158, 115)),
    ("different choices", Rgb(213, 94, 0)),
    ("only Alg 1 found one", Rgb(0, 114, 178)),
    ("only Alg 2 found one", Rgb(204, 121, 167)),
    (NO_SOLUTION, NONE_COLOUR),
    (UNREACHABLE, Rgb::UNREACHABLE),
];

/// Draws the agreement map of a slice.
pub(crate) fn agreement_map(ctx: &mut Ctx, e: &ExperimentData, s: &Slice) -> Result<PlotFiles> {
    let all = AGREEMENT
        .iter()
        .map(|(label, colour)| Category::new(*label, *colour))
        .collect();
    category_map(
        ctx,
        e,
        s,
        &AGREEMENT_MAP,
        "Alg 1 vs Alg 2",
        all,
        agreement_class,
    )
}
