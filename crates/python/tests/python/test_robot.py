"""Models: presets, model files (calibrated ones too), properties, frames; batch results."""

import subprocess
import sys

import numpy as np
import pytest

import urkin
from conftest import seeded_poses


def test_presets_are_listed_and_loaded():
    names = urkin.presets()
    assert len(names) == 18 and "ur5e" in names and "tm5-900" in names and "aubo-i5" in names
    for name in names:
        assert urkin.Robot.preset(name).name == name
    with pytest.raises(ValueError, match='unknown robot preset "ur6"; known presets: ur5-paper'):
        urkin.Robot.preset("ur6")


def test_properties_give_the_model_in_si_units():
    robot = urkin.Robot.preset("ur5e")
    assert robot.dh == {"d1": 0.1625, "a2": -0.425, "a3": -0.3922, "d4": 0.1333, "d5": 0.0997, "d6": 0.0996}
    limits = robot.limits
    np.testing.assert_array_equal(limits["upper"], np.full(6, 2 * np.pi))
    np.testing.assert_array_equal(limits["max_velocity"], np.full(6, np.pi))
    assert robot.joint_names[0] == "shoulder_pan_joint" and len(robot.joint_names) == 6
    np.testing.assert_array_equal(robot.tool, np.eye(4))
    np.testing.assert_array_equal(robot.base, np.eye(4))
    assert robot.geometry == "ur-type-dh"
    assert robot.characteristic_length == pytest.approx(0.425 + 0.3922 + 0.0997, abs=1e-15)
    tm = urkin.Robot.preset("tm5-900")
    assert list(tm.joint_map["signs"]) == [1, -1, -1, -1, 1, 1]


def test_model_files_load_as_the_cli_loads_them(repo):
    models = repo / "experiments" / "models"
    gripper = urkin.Robot.from_file(models / "ur5e-with-gripper.toml")
    assert gripper.name == "ur5e-with-gripper"
    assert gripper.tool[2, 3] == 0.15
    nominal = urkin.Robot.from_file(str(models / "ur5e-default_kinematics.yaml"))
    assert nominal.geometry == "ur-type-dh"
    for calibrated in ("ur5e-calibrated_kinematics.yaml", "ur5e-calibrated.toml"):
        robot = urkin.Robot.from_file(models / calibrated)
        assert robot.geometry == "calibrated-chain"
        q, T = seeded_poses(robot, 200, seed=6)
        ik = robot.ik(T)
        back = robot.fk(np.where(ik.valid[..., None], ik.q, 0.0))
        assert np.abs(back - T[:, None])[ik.valid].max() < 1e-12
        # The calibrated pose differs from the nominal table's by about a millimetre.
        shift = np.abs(robot.fk(q)[:, :3, 3] - urkin.Robot.preset("ur5e").fk(q)[:, :3, 3]).max()
        assert 1e-4 < shift < 1e-2


def test_model_file_errors_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="cannot read model file .*missing.toml"):
        urkin.Robot.from_file(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[dh]\nd1 = 162.5\na2 = -425\na3 = -392\nd4 = 133\nd5 = 99\nd6 = 99\n')
    with pytest.raises(ValueError, match=r"bad\.toml.*is the table in millimetres"):
        urkin.Robot.from_file(bad)
    other = tmp_path / "robot.json"
    other.write_text("{}")
    with pytest.raises(ValueError, match="robot.json"):
        urkin.Robot.from_file(other)


def test_with_tool_and_with_base_move_the_tcp():
    robot = urkin.Robot.preset("ur5e")
    q = np.array([0.3, -1.2, 1.4, -0.9, 1.1, 0.2])
    flange = robot.fk(q)
    tool = np.eye(4)
    tool[2, 3] = 0.1
    tooled = robot.with_tool(tool)
    np.testing.assert_allclose(tooled.fk(q), flange @ tool, atol=1e-15)
    same = robot.with_tool([0, 0, 0.1, 0, 0, 0])
    np.testing.assert_allclose(same.fk(q), tooled.fk(q), atol=1e-15)
    base = robot.with_base([1.0, 2.0, 0.5, 0, 0, np.pi / 2])
    moved = base.fk(q)
    np.testing.assert_allclose(moved[:3, 3], base.base[:3, :3] @ flange[:3, 3] + [1.0, 2.0, 0.5], atol=1e-14)
    # The original is unchanged, and IK undoes both frames.
    np.testing.assert_array_equal(robot.tool, np.eye(4))
    ik = base.with_tool(tool).ik(base.with_tool(tool).fk(q))
    assert np.abs(ik.q[ik.valid] - q).max(axis=1).min() < 1e-9
    with pytest.raises(ValueError, match="tool transform translation is 2000 m long, beyond 1000 m"):
        robot.with_tool([2000.0, 0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match=r"tool: has shape \(3,\); expected \(4, 4\) or \(6,\)"):
        robot.with_tool([0, 0, 1])


def test_margins_det_j_and_sigma_min_vanish_at_the_singularities():
    robot = urkin.Robot.preset("ur5e")
    wrist = [0.2, -1.0, 1.5, -0.5, 0.0, 0.0]
    elbow = [0.2, -1.0, 0.0, -0.5, 1.0, 0.0]
    regular = [0.2, -1.0, 1.5, -0.5, 1.0, 0.0]
    m = robot.margins([wrist, elbow, regular])
    assert m[0, 0] == 0.0 and m[1, 1] < 1e-15 and (m[2] > 0.1).all()
    det = robot.det_j([wrist, elbow, regular])
    assert abs(det[0]) < 1e-15 and abs(det[1]) < 1e-15 and abs(det[2]) > 1e-3
    sigma = robot.sigma_min([wrist, elbow, regular])
    assert sigma[0] < 1e-12 and sigma[1] < 1e-12 and sigma[2] > 1e-2
    dh = robot.dh
    s3, s5 = np.sin(1.5), np.sin(1.0)
    shoulder = dh["d5"] * np.sin(-1.0 + 1.5 - 0.5) + dh["a2"] * np.cos(-1.0) + dh["a3"] * np.cos(0.5)
    np.testing.assert_allclose(det[2], dh["a2"] * dh["a3"] * s3 * s5 * shoulder, rtol=1e-12)


def test_weights_change_algorithm_1s_choice():
    robot = urkin.Robot.preset("ur5e")
    q = np.array([0.3, -1.2, 1.4, -0.9, 1.1, 0.2])
    T = robot.fk(q)
    ik = robot.ik(T)
    prev = ik.q[1] + 0.01  # next to slot 1 (elbow down)
    assert robot.algorithm1(T, prev).slot == 1
    unit = robot.algorithm1(T, prev, weights=np.ones(6))
    assert unit.slot == 1 and unit.distance == robot.algorithm1(T, prev).distance
    # Ignoring every joint that differs between slots 0 and 1 makes slot 0 (the lower) win the tie.
    differs = np.abs(ik.q[0] - ik.q[1]) > 1e-9
    weights = np.where(differs, 0.0, 1.0)
    chosen = robot.algorithm1(T, prev, weights=weights)
    assert chosen.slot == 0
    assert chosen.distance == pytest.approx(np.sqrt(np.sum(weights * (prev - ik.q[0]) ** 2)), abs=1e-15)


def test_batches_equal_single_calls_and_do_not_depend_on_the_thread_count(tmp_path):
    robot = urkin.Robot.preset("ur10e")
    _, T = seeded_poses(robot, 30_000, seed=7)
    batch = robot.ik(T)
    for i in range(0, 30_000, 997):
        single = robot.ik(T[i])
        np.testing.assert_array_equal(single.q, batch.q[i])
        np.testing.assert_array_equal(single.status, batch.status[i])
    out = tmp_path / "one-thread.npy"
    script = (
        "import numpy as np, urkin;"
        "from conftest import seeded_poses;"
        "r = urkin.Robot.preset('ur10e');"
        f"np.save({str(out)!r}, r.ik(seeded_poses(r, 30000, seed=7)[1]).q)"
    )
    env = {"RAYON_NUM_THREADS": "1", "PYTHONPATH": str(__import__("pathlib").Path(__file__).parent)}
    subprocess.run([sys.executable, "-c", script], check=True, env={**__import__("os").environ, **env})
    np.testing.assert_array_equal(np.load(out), batch.q)
