"""Helpers for engine tests: small scenes and hand-placed particles."""
import math

import numpy as np
import pytest

from simcore.scene import load_scene
from simcore.simulator import Simulator, State

DENSITY = 2000.0


def scene(**sections):
    """A scene with the paper's defaults, sections overridden (dicts are merged).

    Loaded as a probe (``unfitted_intervals=True``, kept by ``Scene.replace``): engine tests set dt to
    fractions of t_c without fitting the shear intervals; ``run_shear`` still refuses such a scene.
    """
    base = {"numerics": {"threads": 1}}
    for key, value in sections.items():
        base.setdefault(key, {})
        base[key] = {**base[key], **value} if isinstance(value, dict) else value
    return load_scene(base, unfitted_intervals=True)


def free_space_scene(**effects):
    """No gravity, no glued particles: particles far from the walls only feel each other."""
    eff = {"gravity": False, "rough_walls": False, **effects}
    return scene(effects=eff)


def at_azimuth(r, phi, z):
    return np.array([r * math.cos(phi), r * math.sin(phi), z])


def radial(phi):
    return np.array([math.cos(phi), math.sin(phi), 0.0])


def tangential(phi):
    return np.array([-math.sin(phi), math.cos(phi), 0.0])


def make_sim(sc, pos, radius, vel=None, spin=None, glued=None, **kw):
    st = State.from_particles(pos, radius, sc.material.density, vel=vel, spin=spin, glued=glued)
    return Simulator(sc, st, **kw)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
