"""IK per pose from Python: urkin's package against the `ur-analytic-ik` wheel, same poses, same run.

Not a test: it prints figures for benches/README.md. Needs both packages in one environment:

    python3 -m venv /tmp/bench && . /tmp/bench/bin/activate
    pip install crates/python ur-analytic-ik==0.1.0.post3
    python benches/python/bench_ik.py            # --poses 100000 --repeats 5

Three timings per pose, each the best of `--repeats` runs:
- the wheel: `ur5e.inverse_kinematics(T)` called once per pose in a Python loop (it takes one
  4x4 matrix and returns a list of up to eight solutions, no statuses);
- urkin scalar: `robot.ik(T)` called once per pose in the same loop (eight slots with statuses);
- urkin batch: one `robot.ik(Ts)` on all poses (rayon threads, GIL released).
Both loops walk the same list of (4, 4) arrays, so indexing costs neither. Before timing, every
solution the wheel returns is checked to be one of urkin's valid slots.
"""

import argparse
import os
import platform
import time

import numpy as np

import urkin
from ur_analytic_ik import ur5e


def best_per_pose(run, count, repeats):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best / count * 1e9


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=25)
    args = parser.parse_args()

    robot = urkin.Robot.preset("ur5e")
    rng = np.random.default_rng(args.seed)
    q = rng.uniform(-np.pi, np.pi, (args.poses, 6))
    poses = robot.fk(q)
    single = [np.ascontiguousarray(T) for T in poses]

    # Same arm, same convention: the wheel's FK gives urkin's poses.
    fk_gap = max(np.abs(ur5e.forward_kinematics(*q[i]) - poses[i]).max() for i in range(100))
    solutions = robot.ik(poses[:1000])
    unmatched = 0
    for i in range(1000):
        valid = solutions.q[i][solutions.valid[i]]
        for s in ur5e.inverse_kinematics(single[i]):
            gap = np.abs(np.angle(np.exp(1j * (valid - s)))).max(axis=1)
            unmatched += int(gap.min(initial=np.inf) > 1e-6)

    def wheel():
        for T in single:
            ur5e.inverse_kinematics(T)

    def scalar():
        for T in single:
            robot.ik(T)

    def batch():
        robot.ik(poses)

    wheel_ns = best_per_pose(wheel, args.poses, args.repeats)
    scalar_ns = best_per_pose(scalar, args.poses, args.repeats)
    batch_ns = best_per_pose(batch, args.poses, args.repeats)

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
          f"Python {platform.python_version()}, NumPy {np.__version__}, urkin {urkin.__version__}, "
          f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', 'unset')}")
    print(f"poses: {args.poses} (UR5e, joints uniform in [-pi, pi), seed {args.seed}); "
          f"best of {args.repeats}")
    print(f"check: wheel FK vs urkin FK max gap {fk_gap:.1e}; wheel solutions not among urkin's "
          f"valid slots: {unmatched} (of 1000 poses)")
    print()
    print("| call | ns per pose | wheel / this |")
    print("|---|---|---|")
    print(f"| ur-analytic-ik, one call per pose | {wheel_ns:.0f} | 1.0 |")
    print(f"| urkin `robot.ik(T)`, one call per pose | {scalar_ns:.0f} | {wheel_ns / scalar_ns:.1f} |")
    print(f"| urkin `robot.ik(Ts)`, one batch of {args.poses} | {batch_ns:.0f} | {wheel_ns / batch_ns:.1f} |")


if __name__ == "__main__":
    main()
