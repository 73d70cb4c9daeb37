"""Algorithm 1 against Algorithm 2 over a grid of poses, from Python (a notebook in script form).

Run it after `pip install crates/python` (matplotlib optional, for the figure):

    python experiments/alg1_vs_alg2.py --robot ur5e --out alg1-vs-alg2.png

Each `# %%` cell runs on its own in Jupyter or VS Code. The grid is a vertical slice through the
base axis (x from -1 to 1 m, z from -0.6 to 1.2 m, 2 cm apart) with the flange pointing down, as
the `vertical-xz` sweep of experiments/sweep-ur5e.toml; every pose starts from UR's home.
"""

# %%
import argparse

import numpy as np

import urkin

parser = argparse.ArgumentParser(description="Algorithm 1 vs 2 agreement on a vertical slice")
parser.add_argument("--robot", default="ur5e", help="a preset or a model file")
parser.add_argument("--step", type=float, default=0.02, help="grid spacing (m)")
parser.add_argument("--out", default=None, help="PNG to write (needs matplotlib)")
args, _ = parser.parse_known_args()

robot = urkin.Robot.preset(args.robot) if args.robot in urkin.presets() else urkin.Robot.from_file(args.robot)
home = np.array([0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0])

# %% The poses: a (nz, nx) grid of 4x4 matrices, the tool's z axis pointing down.
x = np.arange(-1.0, 1.0 + 1e-9, args.step)
z = np.arange(-0.6, 1.2 + 1e-9, args.step)
X, Z = np.meshgrid(x, z)
T = np.zeros(X.shape + (4, 4))
T[..., :3, :3] = np.diag([-1.0, 1.0, -1.0])  # a half turn about y
T[..., 0, 3], T[..., 2, 3], T[..., 3, 3] = X, Z, 1.0

# %% Both algorithms on every pose at once, and the slots they choose among.
one = robot.algorithm1(T, home)
two = robot.algorithm2(T, home)
ik = robot.ik(T)
found_both = one.found & two.found
same = found_both & (one.slot == two.slot) & np.all(np.abs(one.q - two.q) < 1e-9, axis=-1)
agree = same | (~one.found & ~two.found)

reachable = one.found.sum()
print(f"{robot.name}: {T.shape[0] * T.shape[1]} poses, {reachable} with a valid solution")
print(f"agree: {agree.mean():.1%} of all poses, {same.sum() / max(reachable, 1):.1%} of those solved")
print(f"Algorithm 2 found none where Algorithm 1 did: {(one.found & ~two.found).sum()}")
print(f"angle values computed per solved pose: Algorithm 1 {one.angles_computed[one.found].mean():.1f}, "
      f"Algorithm 2 {two.angles_computed[two.found].mean():.1f}")
print(f"states Algorithm 2 visited: mean {two.states_visited[two.found].mean():.2f}, "
      f"at most {two.states_visited.max()}")

# %% Where they disagree, how far each moved from home (rad, eq 48) and how near a singularity.
differ = found_both & ~same
if differ.any():
    extra = two.distance[differ] - one.distance[differ]
    print(f"disagreements: {differ.sum()}; Algorithm 2 moves {np.median(extra):.3f} rad more (median)")
    margins = robot.margins(two.q[differ]).min(axis=-1)
    print(f"smallest margin of Algorithm 2's pick there: median {np.median(margins):.3f}")

# %% The agreement map, with the number of valid slots beside it.
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None
    print("matplotlib is not installed: no figure")

if plt is not None:
    code = np.where(~one.found, 0, np.where(same, 1, 2))
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
    extent = (x[0], x[-1], z[0], z[-1])
    cmap = matplotlib.colors.ListedColormap(["#dddddd", "#4c9f70", "#d1495b"])
    left.imshow(code, origin="lower", extent=extent, cmap=cmap, vmin=0, vmax=2)
    left.set(title=f"{robot.name}: Algorithm 1 vs 2 (grey none, green agree, red differ)",
             xlabel="x (m)", ylabel="z (m)")
    image = right.imshow(ik.valid.sum(axis=-1), origin="lower", extent=extent, cmap="viridis")
    right.set(title="valid IK slots", xlabel="x (m)")
    fig.colorbar(image, ax=right)
    out = args.out or "alg1-vs-alg2.png"
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
