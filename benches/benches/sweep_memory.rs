//! Peak memory of a sweep of 10^6 and of 10^7 samples (each in its own process), to show that
//! streaming keeps it flat. Not a criterion benchmark: criterion measures time, and peak
//! resident memory (`VmHWM`) is a property of a whole process.
//!
//! `cargo bench -p urkin-benches --bench sweep_memory` (Linux: reads `/proc/self/status`).
//! Set `URKIN_MEMORY_SIZES=1000000,10000000` to choose the sizes and `URKIN_MEMORY_THREADS`
//! for the worker threads (default 2).

use std::time::Instant;

use urkin_analysis::sweep::{SweepContext, run_sweep};
use urkin_analysis::{Shard, SweepOptions};
use urkin_benches::memory::{CHILD, child_figures, peak_rss_kib, sizes};
use urkin_formats::parse_experiment;
use urkin_kinematics::RobotModel;

fn run_child(samples: u64, threads: usize) {
    let text = format!(
        "name = \"memory\"\nrobot = \"ur5e\"\nprevious = \"ur-home\"\n[[sweep]]\nname = \
         \"random\"\nregion = {{ type = \"joint-random\", count = {samples}, seed = 1 }}\n"
    );
    let experiment = parse_experiment(&text, |n| RobotModel::preset(n).map_err(|e| e.to_string()))
        .expect("experiment");
    let ctx = SweepContext {
        model: &experiment.model,
        settings: &experiment.settings,
        previous: &experiment.previous,
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let options = SweepOptions {
        threads: Some(threads),
        shard: Shard::WHOLE,
        progress: false,
        ..SweepOptions::default()
    };
    let started = Instant::now();
    run_sweep(&ctx, &experiment.sweeps[0], 0, dir.path(), &options).expect("sweep");
    let seconds = started.elapsed().as_secs_f64();
    // One file, or the parts of a large sweep.
    let bytes: u64 = std::fs::read_dir(dir.path())
        .expect("output directory")
        .filter_map(|e| e.ok()?.metadata().ok())
        .map(|m| m.len())
        .sum();
    println!(
        "{samples} {} {seconds:.3} {bytes}",
        peak_rss_kib().unwrap_or(0)
    );
}

fn main() {
    let threads: usize = std::env::var("URKIN_MEMORY_THREADS")
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(2);
    if let Ok(n) = std::env::var(CHILD) {
        run_child(n.parse().expect("sample count"), threads);
        return;
    }
    println!("| samples | peak RSS (MiB) | wall time (s) | samples/s | Parquet size (MiB) |");
    println!("|---:|---:|---:|---:|---:|");
    for n in sizes("1000000,10000000") {
        let fields = child_figures(n, &[], 4);
        println!(
            "| {n} | {:.1} | {:.1} | {:.0} | {:.1} |",
            fields[1] / 1024.0,
            fields[2],
            n as f64 / fields[2],
            fields[3] / (1024.0 * 1024.0)
        );
    }
}
