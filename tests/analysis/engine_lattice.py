"""Snapshots measured by the engine on static packings (no step is taken).

``engine_snapshot(pos, radius, glued)`` builds a ``simcore.simulator.Simulator`` on the
paper's default scene (one thread) and returns its ``snapshot_record()`` as a
one-snapshot Dataset in the snapshot schema: contact counts, fabric and stress
moments come from the engine's own ``measure()``, independent of the analysis.
"""
import numpy as np

from analysis.synthetic import snapshots_from_records
from simcore.scene import load_scene
from simcore.simulator import Simulator, State



def default_scene(**sections):
    base = {"numerics": {"threads": 1}}
    for key, value in sections.items():
        base[key] = {**base.get(key, {}), **value}
    return load_scene(base)


_GEOMETRY = default_scene().geometry
R_I, R_O, WEDGE = _GEOMETRY.R_i, _GEOMETRY.R_o, _GEOMETRY.wedge_angle  # the default scene's walls and wedge


def engine_snapshot(pos, radius, glued=None, **sections):
    """(Dataset, record) of the engine's measurement of the static packing ``pos`` (glued ones last)."""
    sc = default_scene(**sections)
    pos = np.asarray(pos, dtype=float)
    radius = np.broadcast_to(np.asarray(radius, dtype=float), (len(pos),)).copy()
    glued = np.zeros(len(pos), np.int8) if glued is None else np.asarray(glued, np.int8)
    sim = Simulator(sc, State.from_particles(pos, radius, sc.material.density, glued=glued))
    rec = sim.snapshot_record()
    return snapshots_from_records(sc.to_dict(), radius, glued, [rec]), rec
