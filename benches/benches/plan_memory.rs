//! Peak memory of long plans: a slow LIN on ur5e planned into about 10^5 and 10^6 trajectory
//! samples at 500 Hz, once planned only and once also exported to CSV, each in its own process.
//! Not a criterion benchmark: criterion measures time, and peak resident memory (`VmHWM`) is a
//! property of a whole process.
//!
//! `cargo bench -p urkin-benches --bench plan_memory` (Linux: reads `/proc/self/status`). Set
//! `URKIN_MEMORY_SIZES=100000,1000000` to choose the approximate sample counts.

use std::time::Instant;

use urkin_benches::diagonal_lin;
use urkin_benches::memory::{CHILD, child_figures, peak_rss_kib, sizes};
use urkin_export::{Format, write_plan};
use urkin_kinematics::RobotModel;
use urkin_planner::{PlanSettings, plan};

/// The length (m) the speed is set from: the diagonal LIN's, rounded (the sample counts in
/// benches/README follow from it).
const LENGTH: f64 = 0.335;

/// Plans the move at the speed that gives about `samples` ticks; with `export`, writes it as CSV.
fn run_child(samples: u64, export: bool) {
    let model = RobotModel::preset("ur5e").expect("preset");
    let settings = PlanSettings::defaults_for(&model);
    let speed = LENGTH / (samples as f64 * settings.controller_period);
    let (definition, _) = diagonal_lin(&model, speed);
    let started = Instant::now();
    let planned = plan(&definition, &settings).expect("plan");
    let dir = tempfile::tempdir().expect("temp dir");
    if export {
        write_plan(&dir.path().join("plan.csv"), Format::Csv, &planned).expect("export");
    }
    let seconds = started.elapsed().as_secs_f64();
    println!(
        "{} {} {seconds:.3}",
        planned.trajectory.samples.len(),
        peak_rss_kib().unwrap_or(0)
    );
}

fn main() {
    if let Ok(n) = std::env::var(CHILD) {
        let export = std::env::var("URKIN_MEMORY_EXPORT").is_ok();
        run_child(n.parse().expect("sample count"), export);
        return;
    }
    println!("| samples | export | peak RSS (MiB) | bytes per sample | wall time (s) |");
    println!("|---:|---|---:|---:|---:|");
    for n in sizes("100000,1000000") {
        for export in [false, true] {
            let extra: &[(&str, &str)] = if export {
                &[("URKIN_MEMORY_EXPORT", "1")]
            } else {
                &[]
            };
            let fields = child_figures(n, extra, 3);
            let kib = fields[1];
            println!(
                "| {} | {} | {:.1} | {:.0} | {:.2} |",
                fields[0],
                if export { "CSV" } else { "none" },
                kib / 1024.0,
                kib * 1024.0 / fields[0],
                fields[2]
            );
        }
    }
}
