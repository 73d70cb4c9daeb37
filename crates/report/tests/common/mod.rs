//! Synthetic data for the tests and the demo example: every plot kind from small, made-up inputs;
//! and the checks of written reports that several tests share ([`checks`]).
#![allow(dead_code)]

mod checks;
// Not every file that includes this module uses the checks (the demo example does not).
#[allow(unused_imports)]
pub use checks::*;

use std::path::Path;

use urkin_report::*;

/// Cell centres from `lo` to `hi` in `n` steps.
pub fn axis(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// A made-up horizontal slice: reachable in an annulus, nearest family by a toy margin.
pub fn family_grid(n: usize) -> Grid2<FamilyCell> {
    Grid2::from_fn(axis(-0.9, 0.9, n), axis(-0.9, 0.9, n), |x, y| {
        let r = x.hypot(y);
        if !(0.12..=0.85).contains(&r) {
            return FamilyCell::Unreachable;
        }
        let shoulder = r - 0.1;
        let elbow = 0.86 - r;
        let wrist = 0.4 * (3.0 * y.atan2(x)).sin().abs() + 0.002;
        let (family, margin) = [
            (Family::Shoulder, shoulder),
            (Family::Elbow, elbow),
            (Family::Wrist, wrist),
        ]
        .into_iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
        FamilyCell::Reachable { family, margin }
    })
}

/// log10 |det J| on the same slice, `None` where unreachable.
pub fn det_grid(n: usize) -> Grid2<Option<f64>> {
    let fam = family_grid(n);
    Grid2 {
        xs: fam.xs.clone(),
        ys: fam.ys.clone(),
        values: fam
            .values
            .iter()
            .map(|c| match c {
                FamilyCell::Unreachable => None,
                FamilyCell::Reachable { margin, .. } => Some((margin * 0.3).log10()),
            })
            .collect(),
    }
}

/// Number of solutions (as category indices 0..=4 for 0, 2, 4, 6, 8) on a vertical slice.
pub fn count_grid(n: usize) -> Grid2<Option<usize>> {
    Grid2::from_fn(axis(-0.9, 0.9, n), axis(-0.5, 1.1, n), |x, z| {
        let r = x.hypot(z - 0.1);
        if r > 0.85 {
            Some(0)
        } else if x.abs() < 0.05 {
            Some(2)
        } else if r < 0.2 {
            Some(3)
        } else {
            Some(4)
        }
    })
}

/// Categories for [`count_grid`].
pub fn count_categories() -> Vec<Category> {
    let mut c = vec![Category::new("0 (unreachable)", Rgb::UNREACHABLE)];
    c.extend(Category::palette(["2", "4", "6", "8"]));
    c
}

/// Agreement rate against distance, per family.
pub fn rate_series() -> Vec<Series> {
    let d: Vec<f64> = (0..12)
        .map(|i| 10f64.powf(-4.0 + 0.35 * i as f64))
        .collect();
    ["wrist", "elbow", "shoulder"]
        .iter()
        .enumerate()
        .map(|(k, name)| {
            Series::new(
                *name,
                d.iter()
                    .map(|&x| (x, 1.0 - 0.6 / (1.0 + (x * 10f64.powi(k as i32 + 2)).sqrt())))
                    .collect(),
            )
        })
        .collect()
}

/// Jump sizes per strategy.
pub fn jump_samples() -> Vec<Sample> {
    let mk = |seed: u64, scale: f64| -> Vec<f64> {
        let mut s = seed;
        (0..400)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (s >> 11) as f64 / (1u64 << 53) as f64;
                -scale * (1.0 - u).ln()
            })
            .collect()
    };
    vec![
        Sample::new("least motion", mk(1, 0.2)),
        Sample::new("same branch", mk(2, 0.5)),
        Sample::new("FSM", mk(3, 0.9)),
    ]
}

/// A 4 s trajectory of six joints.
pub fn joint_data() -> (Vec<f64>, Vec<JointSeries>) {
    let t: Vec<f64> = (0..=400).map(|i| i as f64 * 0.01).collect();
    let joints = (0..6)
        .map(|j| {
            let a = 1.0 + 0.3 * j as f64;
            JointSeries::symmetric(
                format!("joint {}", j + 1),
                t.iter().map(|&t| a * (1.3 * t + j as f64).sin()).collect(),
                Some(if j == 5 { 1.5 } else { 3.15 }),
            )
        })
        .collect();
    (t, joints)
}

/// A helix-like TCP path.
pub fn tcp_points() -> Vec<[f64; 3]> {
    (0..=200)
        .map(|i| {
            let s = i as f64 / 200.0;
            let a = 4.0 * std::f64::consts::PI * s;
            let r = 0.1 + 0.08 * s;
            [0.4 + r * a.cos(), 0.1 + r * a.sin(), 0.2 + 0.3 * s]
        })
        .collect()
}

/// Draws every plot kind into `dir`, with `title` as the title of each; returns
/// `(name of the plot kind, files)`.
pub fn all_plots(dir: &Path, title: &str) -> Result<Vec<(&'static str, PlotFiles)>> {
    let mut out = Vec::new();
    let xy = |t: &str| Labels::new(t, "x (m)", "y (m)");
    out.push((
        "family map",
        family_map(
            dir,
            "family",
            &xy(title),
            &family_grid(41),
            &FamilyMapOptions {
                colorbar_label: "log10 margin (m)".into(),
                near_singular: Some(0.01),
                ..Default::default()
            },
        )?,
    ));
    out.push((
        "scalar heatmap",
        scalar_heatmap(
            dir,
            "detj",
            &xy(title),
            &det_grid(41),
            &HeatmapOptions {
                colorbar_label: "log10 |det J| (m^3)".into(),
                ..Default::default()
            },
        )?,
    ));
    out.push((
        "discrete heatmap",
        discrete_heatmap(
            dir,
            "solutions",
            &Labels::new(title, "r (m)", "z (m)"),
            &count_grid(41),
            &count_categories(),
            "valid solutions",
            true,
        )?,
    ));
    out.push((
        "line chart",
        line_chart(
            dir,
            "rate",
            &Labels::new(title, "distance to singularity (rad)", "agreement rate (-)"),
            &rate_series(),
            &LineChartOptions {
                log_x: true,
                markers: true,
                y_range: Some((0.0, 1.05)),
            },
        )?,
    ));
    out.push((
        "histogram",
        grouped_histogram(
            dir,
            "jumps",
            &Labels::new(title, "jump size (rad)", "count (-)"),
            &uniform_bins(0.0, 3.0, 15),
            &jump_samples(),
            &HistogramOptions { log_y: true },
        )?,
    ));
    let (t, joints) = joint_data();
    out.push((
        "joint panels",
        joint_panels(
            dir,
            "position",
            &Labels::new(title, "time (s)", "position (rad)"),
            &t,
            &joints,
        )?,
    ));
    out.push((
        "tcp path",
        tcp_path(dir, "tcp", title, "base", &tcp_points())?,
    ));
    Ok(out)
}
