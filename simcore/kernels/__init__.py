"""The time-step kernels: a package written once and specialised per set of effects.

Contract: this package is a template. ``simcore.simulator.make_kernels(spec)`` writes a copy of it with
the effect constants of :mod:`.effects` replaced by the spec's values and imports that copy, so all
its modules are rewritten together, per spec; numba treats module globals as compile-time constants,
so an effect that is off is removed from the machine code (not branched over), and ``cache=True``
works because each copy is a set of real files with fixed contents. Imported directly, this package
is the "everything on" kernel (the step does not run it: see ``make_kernels``).

Modules, each importing only those above it:
- :mod:`.effects`: the effect constants (the only lines a copy changes);
- :mod:`.layout`: the parameter vector's slots, the records ``advance`` takes, status codes;
- :mod:`.forces`: one contact, the pair batches, the walls, ``compute_forces``;
- :mod:`.integration`: kicks, drift, glued placement, ``advance`` (velocity Verlet);
- :mod:`.measurement`: a snapshot's contact sums, ``contact_state``, the kinetic and potential energy.
"""
from .effects import (ENERGY, FRICTION, GRAVITY, NORMAL_DAMPING, PERIODIC, ROTATING_WALLS, ROTATION,  # noqa: F401
                      ROUGH_WALLS, TANGENTIAL_DAMPING)
from .forces import BATCH, compute_forces  # noqa: F401
from .integration import advance, kick_drift, place_glued, reduce_and_kick  # noqa: F401
from .measurement import contact_state, kinetic_potential, measure  # noqa: F401
