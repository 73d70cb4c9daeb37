"""Shapes, dtypes and bad arrays: what every entry point takes, returns and refuses."""

import numpy as np
import pytest

import urkin
from conftest import seeded_poses

ROBOT = urkin.Robot.preset("ur5e")
Q0 = np.array([0.3, -1.2, 1.4, -0.9, 1.1, 0.2])


def test_leading_dimensions_are_kept_by_every_method():
    q, _ = seeded_poses(ROBOT, 24, seed=1)
    q = q.reshape(2, 3, 4, 6)
    T = ROBOT.fk(q)
    assert T.shape == (2, 3, 4, 4, 4) and T.dtype == np.float64
    ik = ROBOT.ik(T)
    assert ik.q.shape == (2, 3, 4, 8, 6) and ik.q.dtype == np.float64
    assert ik.status.shape == (2, 3, 4, 8) and ik.status.dtype == np.uint8
    assert ik.valid.dtype == np.bool_ and ik.valid.shape == (2, 3, 4, 8)
    assert ik.duplicate_of.dtype == np.int8
    assert ik.reachable.shape == (2, 3, 4)
    assert ik.status_names.shape == (2, 3, 4, 8)
    for selection in (ROBOT.algorithm1(T, Q0), ROBOT.algorithm2(T, q)):
        assert selection.found.shape == (2, 3, 4)
        assert selection.slot.dtype == np.int8
        assert selection.q.shape == (2, 3, 4, 6)
        assert selection.distance.dtype == np.float64
        assert selection.angles_computed.dtype == np.int32
        assert selection.trace.dtype == np.uint8 and selection.trace.shape[:3] == (2, 3, 4)
    assert ROBOT.margins(q).shape == (2, 3, 4, 3)
    assert ROBOT.det_j(q).shape == (2, 3, 4)
    assert ROBOT.sigma_min(q).shape == (2, 3, 4)
    assert ROBOT.slot_of(q).shape == (2, 3, 4) and ROBOT.slot_of(q).dtype == np.int8


def test_a_single_item_gives_arrays_without_leading_dimensions():
    T = ROBOT.fk(Q0)
    assert T.shape == (4, 4)
    ik = ROBOT.ik(T)
    assert ik.q.shape == (8, 6) and ik.reachable.shape == ()
    assert ROBOT.det_j(Q0).shape == ()
    assert ROBOT.algorithm2(T, Q0).trace.shape == (5,)  # straight through: 1, 5, 6, 3, 24


def test_an_empty_batch_gives_empty_results():
    ik = ROBOT.ik(np.zeros((0, 4, 4)))
    assert ik.q.shape == (0, 8, 6)
    assert ROBOT.fk(np.zeros((0, 6))).shape == (0, 4, 4)
    assert ROBOT.algorithm2(np.zeros((0, 4, 4)), Q0).trace.shape == (0, 0)


def test_the_solutions_are_those_of_the_joints_that_made_the_poses():
    q, T = seeded_poses(ROBOT, 500, seed=2)
    ik = ROBOT.ik(T)
    slots = ROBOT.slot_of(q)
    found = ik.q[np.arange(500), slots]
    # Every configuration lies in the slot of its branch (up to windings), where that slot is valid.
    ok = ik.valid[np.arange(500), slots]
    assert ok.mean() > 0.99
    diff = np.angle(np.exp(1j * (found[ok] - q[ok])))
    assert np.abs(diff).max() < 1e-9
    # And every valid slot puts the TCP on the pose.
    back = ROBOT.fk(np.where(ik.valid[..., None], ik.q, 0.0))
    err = np.abs(back - T[:, None])[ik.valid]
    assert err.max() < 1e-12


def test_float32_integer_and_list_inputs_are_converted_to_float64():
    T = ROBOT.fk(Q0)
    exact = ROBOT.ik(T)
    as_list = ROBOT.ik(T.tolist())
    np.testing.assert_array_equal(as_list.q, exact.q)
    single = ROBOT.ik(T.astype(np.float32))
    # float32 rounds the pose by about 1e-8; the rotation is within the input tolerance.
    assert single.q.dtype == np.float64
    np.testing.assert_allclose(single.q, exact.q, atol=1e-5)
    assert ROBOT.fk(np.zeros(6, dtype=np.int64)).dtype == np.float64
    np.testing.assert_array_equal(ROBOT.fk(np.zeros(6, dtype=np.int32)), ROBOT.fk(np.zeros(6)))


def test_non_contiguous_inputs_are_read_through_their_strides():
    q, T = seeded_poses(ROBOT, 40, seed=3)
    fortran = np.asfortranarray(T)
    strided = np.stack([T, T], axis=1)[:, 1]
    transposed_twice = T.transpose(0, 2, 1).copy().transpose(0, 2, 1)
    reference = ROBOT.ik(T)
    for variant in (fortran, strided, transposed_twice, T[::2]):
        assert not variant.flags.c_contiguous
        got = ROBOT.ik(variant)
        want = reference.q[::2] if variant.shape[0] == 20 else reference.q
        np.testing.assert_array_equal(got.q, want)
    np.testing.assert_array_equal(ROBOT.fk(q[:, ::-1][:, ::-1]), ROBOT.fk(q))
    np.testing.assert_array_equal(ROBOT.fk(np.asfortranarray(q)), ROBOT.fk(q))


def test_nan_and_infinite_values_are_refused_naming_the_item():
    T = ROBOT.fk(np.tile(Q0, (2, 3, 1)))
    T[1, 2, 0, 3] = np.nan
    with pytest.raises(ValueError, match=r"^T\[1, 2\]: pose element \(1, 4\) is not finite \(NaN\)$"):
        ROBOT.ik(T)
    with pytest.raises(ValueError, match=r"^pose element \(1, 4\) is not finite \(NaN\)$"):
        ROBOT.ik(T[1, 2])
    q = np.tile(Q0, (3, 1))
    q[2, 4] = np.inf
    for method in (ROBOT.fk, ROBOT.margins, ROBOT.det_j, ROBOT.sigma_min, ROBOT.slot_of):
        with pytest.raises(ValueError, match=r"^q\[2\]: joint 5 is not finite \(inf\)$"):
            method(q)
    prev = np.array(Q0)
    prev[0] = np.nan
    with pytest.raises(ValueError, match="previous joint 1 is not finite"):
        ROBOT.algorithm2(ROBOT.fk(Q0), prev)


def test_the_first_bad_item_is_named_in_a_parallel_batch():
    q, T = seeded_poses(ROBOT, 20000, seed=4)
    T[17001, 3, 3] = 2.0
    T[15000, 0, 0] = np.nan
    with pytest.raises(ValueError, match=r"^T\[15000\]: pose element \(1, 1\) is not finite"):
        ROBOT.ik(T)


def test_malformed_arrays_are_refused_with_the_shape_expected():
    with pytest.raises(ValueError, match=r"T has shape \(3, 4\); expected \(\.\.\., 4, 4\)"):
        ROBOT.ik(np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"q has shape \(2, 7\); expected \(\.\.\., 6\)"):
        ROBOT.fk(np.zeros((2, 7)))
    with pytest.raises(ValueError, match=r"q has shape \(\); expected"):
        ROBOT.fk(1.0)
    with pytest.raises(ValueError, match="T is not an array of numbers"):
        ROBOT.ik([[1, 2, 3, 4], [1, 2]])
    with pytest.raises(TypeError, match="T must hold real numbers"):
        ROBOT.ik(np.full((4, 4), "1"))
    with pytest.raises(TypeError, match="q must hold real numbers"):
        ROBOT.fk(np.zeros(6, dtype=complex))
    with pytest.raises(TypeError, match="q must hold real numbers"):
        ROBOT.fk(np.zeros(6, dtype=bool))
    with pytest.raises(ValueError, match=r"prev has shape \(3, 6\); expected \(6,\)"):
        ROBOT.algorithm1(ROBOT.fk(np.zeros((2, 6))), np.zeros((3, 6)))


def test_matrices_that_are_not_rigid_transforms_are_refused_with_the_cores_message():
    T = ROBOT.fk(Q0)
    shear = T.copy()
    shear[0, 1] += 0.1
    with pytest.raises(ValueError, match=r"rotation is not orthonormal: max \|R\^T R - I\|"):
        ROBOT.ik(shear)
    bottom = T.copy()
    bottom[3, 0] = 1.0
    with pytest.raises(ValueError, match=r"homogeneous transform has last row \[1\.0, 0\.0, 0\.0, 1\.0\]"):
        ROBOT.ik(bottom)
    mirror = T.copy()
    mirror[:3, 0] *= -1
    with pytest.raises(ValueError, match="a reflection, not a rotation"):
        ROBOT.algorithm1(mirror, Q0)


def test_bad_settings_are_refused():
    T = ROBOT.fk(Q0)
    with pytest.raises(ValueError, match='unknown profile "fast"; known profiles: paper, default'):
        ROBOT.ik(T, profile="fast")
    with pytest.raises(ValueError, match="weights: item 2 is -1; a weight must be finite and non-negative"):
        ROBOT.algorithm1(T, Q0, weights=[1, -1, 1, 1, 1, 1])
    with pytest.raises(ValueError, match=r"weights has shape \(2, 6\)"):
        ROBOT.algorithm1(T, Q0, weights=np.ones((2, 6)))
    with pytest.raises(ValueError, match="previous joint 2 = 2e1 rad is beyond"):
        ROBOT.algorithm2(T, [0, 20, 0, 0, 0, 0])
