"""`urkin.plan`: files and dicts, the trajectory arrays, errors with the CLI's messages."""

import numpy as np
import pytest

import urkin

CLEAN = {
    "robot": "ur5e",
    "strategy": "optimal",
    "start": [0.0, -1.9, 1.9, -1.5708, -1.5708, 0.0],
    "tool": {"translation": [0.0, 0.0, 0.1]},
    "sampling": {"max_linear_step": 0.005, "max_angular_step": 0.02},
    "segments": [
        {"type": "lin", "pose": [-0.45, -0.133, 0.30, 2.2214, 2.2214, 0.0], "max_linear_speed": 0.25},
        {"type": "lin", "pose": [-0.45, 0.05, 0.30, 2.2214, 2.2214, 0.0], "max_linear_speed": 0.25},
        {
            "type": "circ",
            "via": [-0.40, 0.12, 0.30, 2.2214, 2.2214, 0.0],
            "pose": [-0.33, 0.05, 0.30, 2.2214, 2.2214, 0.0],
            "max_linear_speed": 0.1,
        },
        # Integers stand for floats, as in a path file.
        {"type": "ptp", "joints": [0, -1.9, 1.9, -1.5708, -1.5708, 0]},
    ],
}


def test_a_dict_plans_as_the_file_with_the_same_content(repo):
    from_file = urkin.plan(repo / "experiments" / "plan-clean.toml")
    from_dict = urkin.plan(CLEAN)
    assert from_dict.report == from_file.report
    np.testing.assert_array_equal(from_dict.q, from_file.q)


def test_the_trajectory_arrays_are_consistent(repo):
    planned = urkin.plan(str(repo / "experiments" / "plan-clean.toml"), strategy="alg1", rate=250)
    n = planned.t.shape[0]
    assert planned.period == pytest.approx(1 / 250, rel=1e-15)
    np.testing.assert_allclose(np.diff(planned.t), planned.period, rtol=0, atol=1e-9)
    assert planned.report["strategy"] == "alg1" and planned.report["trajectory_samples"] == n
    for name in ("q", "qd", "qdd"):
        assert getattr(planned, name).shape == (n, 6)
    assert planned.slot.dtype == np.int8 and planned.slot.shape == (n,)
    # The TCP is FK of q for the robot with the path's tool; the motion starts and ends at rest.
    np.testing.assert_allclose(planned.robot.fk(planned.q), planned.tcp, atol=1e-12)
    np.testing.assert_allclose(planned.robot.tool[2, 3], 0.1)
    assert np.abs(planned.qd[[0, -1]]).max() == 0.0
    limit = planned.robot.limits["max_velocity"]
    assert (np.abs(planned.qd) <= limit * (1 + 1e-9)).all()
    np.testing.assert_array_equal(planned.slot, planned.robot.slot_of(planned.q))


def test_bad_paths_raise_with_the_clis_messages(repo, tmp_path):
    with pytest.raises(FileNotFoundError, match="cannot read path file .*nothing.toml"):
        urkin.plan(tmp_path / "nothing.toml")
    with pytest.raises(ValueError, match='unknown strategy "fastest"; known: alg1, alg2, optimal'):
        urkin.plan(CLEAN, strategy="fastest")
    with pytest.raises(ValueError, match="rate -5 must be a positive number of Hz"):
        urkin.plan(CLEAN, rate=-5.0)
    bad = dict(CLEAN, robot="ur6")
    with pytest.raises(ValueError, match='path dict: robot "ur6" is neither a preset .* nor an existing model file'):
        urkin.plan(bad)
    short = dict(CLEAN, start=[0.0, 1.0])
    with pytest.raises(ValueError, match="start has 2 values, expected 6"):
        urkin.plan(short)
    with pytest.raises(ValueError, match="path dict"):
        urkin.plan(dict(CLEAN, start=[float("nan")] * 6))
    with pytest.raises(ValueError, match="None has no meaning"):
        urkin.plan(dict(CLEAN, strategy=None))
    file = tmp_path / "far.toml"
    file.write_text(
        'robot = "ur5e"\nstart = [0.0, -1.9, 1.9, -1.5708, -1.5708, 0.0]\n'
        '[[segments]]\ntype = "lin"\npose = [3.0, 0.0, 0.3, 0.0, 3.1416, 0.0]\n'
    )
    with pytest.raises(ValueError, match=r"far\.toml: "):
        urkin.plan(file)


def test_model_files_in_a_path_file_are_relative_to_it(repo, tmp_path):
    text = (repo / "experiments" / "plan-clean.toml").read_text()
    model = (repo / "experiments" / "models" / "ur5e-calibrated_kinematics.yaml").read_text()
    (tmp_path / "arm.yaml").write_text(model)
    (tmp_path / "path.toml").write_text(text.replace('robot = "ur5e"', 'robot = "arm.yaml"'))
    planned = urkin.plan(tmp_path / "path.toml", strategy="alg1")
    assert planned.robot.geometry == "calibrated-chain"
    np.testing.assert_allclose(planned.robot.fk(planned.q), planned.tcp, atol=1e-12)
