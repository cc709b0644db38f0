"""Shared fixtures: small real shapes for fast physics tests."""

from __future__ import annotations

import numpy as np
import pytest

from placebot.geometry.primitives import box
from placebot.geometry.transforms import make_pose
from placebot.shapes.base import Shape


def make_box(extents=(0.06, 0.04, 0.10), density=700.0, name="box") -> Shape:
    """A box object with its origin at the centre of its bottom face (z up)."""
    return Shape(
        name=name,
        kind="object",
        parts=(box(extents, make_pose(t=[0.0, 0.0, extents[2] / 2])),),
        params={"extents_m": list(extents)},
        frame="bottom centre",
        density_kg_m3=density,
    )


@pytest.fixture(scope="session")
def test_box() -> Shape:
    return make_box()


@pytest.fixture(scope="session")
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)
