"""The package's answers against what the `urkin` binary prints for the same inputs.

The inputs go to the binary as 4x4 matrices (`--matrix`), the same path `Robot.ik` takes, so
joint angles must agree bit for bit, not only within a tolerance.
"""

import numpy as np
import pytest

import urkin
from conftest import joints_or_nan


def robot_named(repo, name):
    if "/" in name:
        return urkin.Robot.from_file(repo / name)
    return urkin.Robot.preset(name)


def cases_by_robot(golden):
    grouped = {}
    for case in golden["ik"]:
        grouped.setdefault((case["robot"], case["profile"]), []).append(case)
    return grouped


def test_the_golden_file_covers_every_kind_of_arm_and_status(golden):
    robots = {case["robot"] for case in golden["ik"]}
    assert len(robots) == 6
    statuses = {slot["status"] for case in golden["ik"] for slot in case["output"]["slots"]}
    assert {"valid", "unreachable", "out-of-reach"} <= statuses
    geometries = {case["output"]["geometry"] for case in golden["ik"]}
    assert geometries == {"ur-type-dh", "calibrated-chain"}


def test_ik_slots_match_the_cli_bit_for_bit(golden, repo):
    for (name, profile), cases in cases_by_robot(golden).items():
        robot = robot_named(repo, name)
        T = np.array([c["matrix"] for c in cases]).reshape(-1, 4, 4)
        batch = robot.ik(T, profile=profile)
        assert batch.q.shape == (len(cases), 8, 6)
        for k, case in enumerate(cases):
            out = case["output"]
            single = robot.ik(T[k], profile=profile)
            for ik in (single, batch):
                index = () if ik is single else (k,)
                assert bool(ik.reachable[index]) == out["reachable"]
                assert int(ik.valid[index].sum()) == out["valid_count"]
                for slot in out["slots"]:
                    i = slot["slot"]
                    where = f"{name} case {k} slot {i}"
                    assert ik.status_names[index][i] == slot["status"], where
                    assert urkin.STATUS_NAMES[ik.status[index][i]] == slot["status"], where
                    assert ik.labels[i] == slot["label"] == urkin.BRANCH_LABELS[i]
                    assert urkin.BRANCH_SIGNS[i] == slot["signs"]
                    expected_dup = -1 if slot["duplicate_of"] is None else slot["duplicate_of"]
                    assert ik.duplicate_of[index][i] == expected_dup, where
                    np.testing.assert_array_equal(
                        ik.q[index][i], joints_or_nan(slot["q"]), err_msg=where
                    )


def check_choice(selection, index, chosen, robot, where):
    if chosen is None:
        assert not selection.found[index], where
        assert selection.slot[index] == -1
        assert np.isnan(selection.q[index]).all() and np.isnan(selection.distance[index])
        return
    assert selection.found[index], where
    assert selection.slot[index] == chosen["slot"], where
    np.testing.assert_array_equal(selection.q[index], chosen["q"], err_msg=where)
    assert selection.distance[index] == chosen["diff"], where
    q = selection.q[index]
    assert robot.det_j(q) == chosen["det_m3"], where
    margins = robot.margins(q)
    assert list(margins) == [chosen["margins"][f] for f in urkin.MARGIN_FAMILIES], where


def test_algorithms_1_and_2_match_the_cli(golden, repo):
    for (name, profile), cases in cases_by_robot(golden).items():
        robot = robot_named(repo, name)
        T = np.array([c["matrix"] for c in cases]).reshape(-1, 4, 4)
        prev = np.array([c["prev"] for c in cases])
        one = robot.algorithm1(T, prev, profile=profile)
        two = robot.algorithm2(T, prev, profile=profile)
        assert one.algorithm == "alg1" and two.algorithm == "alg2"
        assert one.trace.shape == (len(cases), 0)
        for k, case in enumerate(cases):
            out = case["output"]
            where = f"{name} case {k}"
            check_choice(one, k, out["alg1"], robot, where + " alg1")
            alg2 = out["alg2"]
            check_choice(two, k, alg2 if alg2["found"] else None, robot, where + " alg2")
            n = two.states_visited[k]
            assert list(two.trace[k][:n]) == alg2["trace"], where
            assert not two.trace[k][n:].any()
            assert two.angles_computed[k] == alg2["angles_computed"], where
            # One pose at a time gives the same as the batch.
            single = robot.algorithm2(T[k], prev[k], profile=profile)
            assert single.slot == two.slot[k]
            assert list(single.trace[: single.states_visited]) == alg2["trace"]


def test_fk_and_singularity_figures_match_the_cli(golden, repo):
    for case in golden["fk"]:
        robot = robot_named(repo, case["robot"])
        out = case["output"]
        q = np.array(case["joints"])
        np.testing.assert_array_equal(robot.fk(q), np.array(out["matrix"]))
        report = out["singularity"]
        assert robot.sigma_min(q) == report["sigma_min"]
        assert list(robot.margins(q)) == [report["margins"][f] for f in urkin.MARGIN_FAMILIES]
        # det J: eq 46 on a UR-type table, the chain's own Jacobian on a calibrated arm.
        exact = "det_numeric_m3" if out["geometry"] == "calibrated-chain" else "det_j_m3"
        assert robot.det_j(q) == report.get(exact, out.get(exact)), case["robot"]
        assert robot.geometry == out["geometry"]


def test_the_papers_experiment_matches_urkin_paper(golden):
    paper = golden["paper"]
    robot = urkin.Robot.preset(paper["robot"])
    targets = np.array([t["target"] for t in paper["tests"]])
    prev = np.array(paper["prev"])
    T = robot.fk(targets)
    ik = robot.ik(T, profile="paper")
    one = robot.algorithm1(T, prev, profile="paper")
    two = robot.algorithm2(T, prev, profile="paper")
    agree = []
    for k, test in enumerate(paper["tests"]):
        where = f"test {test['test']}"
        assert list(np.flatnonzero(ik.valid[k])) == test["valid_slots"], where
        assert list(ik.status_names[k]) == test["slot_statuses"], where
        for selection, chosen in ((one, test["alg1"]), (two, test["alg2"])):
            assert bool(selection.found[k]) == (chosen is not None), where
            if chosen is not None:
                assert selection.slot[k] == chosen["slot"], where
                # The binary solves the pose FK gives; here it goes through a 4x4 matrix first.
                np.testing.assert_allclose(selection.q[k], chosen["q"], rtol=0, atol=1e-12)
                assert abs(robot.det_j(selection.q[k]) * 1e9 - chosen["det_mm3"]) < 1e-6
        n = two.states_visited[k]
        assert list(two.trace[k][:n]) == test["alg2_trace"], where
        assert one.angles_computed[k] == test["alg1_angles_computed"], where
        assert two.angles_computed[k] == test["alg2_angles_computed"], where
        same = (not one.found[k] and not two.found[k]) or (
            one.found[k]
            and two.found[k]
            and one.slot[k] == two.slot[k]
            and np.array_equal(one.q[k], two.q[k])
        )
        agree.append(bool(same))
    assert [t["test"] for t, a in zip(paper["tests"], agree) if not a] == paper["disagreements"]


@pytest.mark.parametrize("index", [0, 1])
def test_plan_reports_match_urkin_plan(golden, repo, index):
    case = golden["plan"][index]
    planned = urkin.plan(repo / case["path"], strategy=case["strategy"], rate=case["rate"])
    assert planned.report == case["report"]
    n = case["report"]["trajectory_samples"]
    assert planned.t.shape == (n,) and planned.q.shape == (n, 6) and planned.tcp.shape == (n, 4, 4)
    assert planned.period == case["report"]["controller_period_s"]
