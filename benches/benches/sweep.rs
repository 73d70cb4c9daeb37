//! Sweep throughput on 1 and 2 worker threads (samples per second, Parquet output included).
//!
//! `cargo bench -p urkin-benches --bench sweep` (add `-- --quick` for a fast pass). The sweep is
//! a box grid of 39 x 39 x 19 points times 8 random orientations (231,192 samples, seven full
//! chunks and a part, so computing one chunk overlaps writing the previous one as in a long
//! sweep) on ur5e, the shape of a workspace map; the output goes to a temporary directory.
//!
//! `sweep/two_at_once/1` runs two one-thread sweeps at the same time, each on its own thread
//! with its own pool and output directory: `2 x threads/1 / two_at_once/1` is how much two cores
//! gave two independent copies of the work in the same run, a reference for the two-thread
//! speed-up `threads/1 / threads/2`. It is not a strict ceiling: the copies share one allocator
//! and each holds its own chunk, so they can contend more than one sweep on two threads.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use urkin_analysis::sweep::{SweepContext, run_sweep};
use urkin_analysis::{Shard, SweepOptions};
use urkin_formats::parse_experiment;
use urkin_kinematics::RobotModel;

const EXPERIMENT: &str = r#"
name = "bench"
robot = "ur5e"
previous = "ur-home"
[[sweep]]
name = "box"
region = { type = "box", min = [-0.95, -0.95, -0.2], max = [0.95, 0.95, 0.7], resolution = 0.05 }
orientations = { type = "random", count = 8, seed = 3 }
"#;

fn sweep_throughput(c: &mut Criterion) {
    let experiment = parse_experiment(EXPERIMENT, |n| {
        RobotModel::preset(n).map_err(|e| e.to_string())
    })
    .expect("benchmark experiment");
    let sweep = &experiment.sweeps[0];
    let ctx = SweepContext {
        model: &experiment.model,
        settings: &experiment.settings,
        previous: &experiment.previous,
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let mut group = c.benchmark_group("sweep");
    group.throughput(Throughput::Elements(sweep.len()));
    group.sample_size(10);
    for threads in [1usize, 2] {
        let options = SweepOptions {
            threads: Some(threads),
            shard: Shard::WHOLE,
            progress: false,
            ..SweepOptions::default()
        };
        group.bench_with_input(BenchmarkId::new("threads", threads), &options, |b, o| {
            b.iter(|| run_sweep(&ctx, sweep, 0, dir.path(), o).expect("sweep runs"))
        });
    }
    let one = SweepOptions {
        threads: Some(1),
        ..SweepOptions::default()
    };
    let pair = [
        tempfile::tempdir().expect("temp dir"),
        tempfile::tempdir().expect("temp dir"),
    ];
    group.throughput(Throughput::Elements(2 * sweep.len()));
    group.bench_function(BenchmarkId::new("two_at_once", 1), |b| {
        b.iter(|| {
            std::thread::scope(|scope| {
                let runs = pair.each_ref().map(|out| {
                    scope.spawn(|| run_sweep(&ctx, sweep, 0, out.path(), &one).expect("sweep runs"))
                });
                runs.map(|run| run.join().expect("sweep thread"))
            })
        })
    });
    group.finish();
}

criterion_group!(benches, sweep_throughput);
criterion_main!(benches);
