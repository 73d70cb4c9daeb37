"""Shared fixtures: the repository root and the values the `urkin` binary prints."""

import json
import pathlib

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[4]
GOLDEN = REPO / "crates" / "python" / "tests" / "golden" / "cli.json"


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="session")
def golden():
    # Written by crates/cli/tests/python_golden.rs, which also checks it is what the binary
    # prints today.
    return json.loads(GOLDEN.read_text())


def joints_or_nan(q):
    """A slot's joints as the CLI prints them (null where undetermined) as NumPy values."""
    return np.full(6, np.nan) if q is None else np.array(q, dtype=float)


def seeded_poses(robot, count, seed):
    """TCP poses of seeded random joint vectors, uniform in [-pi, pi)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (count, 6))
    return q, robot.fk(q)
