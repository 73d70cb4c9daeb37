"""The installed package documents itself: docstrings with units and shapes, type stubs."""

import importlib.resources
import inspect

import urkin


def test_help_of_ik_tells_shapes_and_units():
    doc = urkin.Robot.ik.__doc__
    assert "(..., 4, 4)" in doc and "(..., 8, 6)" in doc and "rad" in doc and "metres" in doc
    assert "(T, profile='default')" in str(inspect.signature(urkin.Robot.ik)) or "T" in doc
    for name in ("fk", "ik", "algorithm1", "algorithm2", "margins", "det_j", "sigma_min", "slot_of"):
        assert getattr(urkin.Robot, name).__doc__, name
    assert "(N, 6)" in urkin.plan.__doc__


def test_the_stubs_ship_with_the_package_and_name_every_public_item():
    files = importlib.resources.files("urkin")
    assert (files / "py.typed").is_file()
    stub = (files / "_urkin.pyi").read_text()
    for name in urkin.__all__:
        if name != "__version__":
            assert name in stub, name
    for name in dir(urkin.Robot):
        if not name.startswith("_"):
            assert f"def {name}(" in stub, name
