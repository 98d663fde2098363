"""The effect constants of one kernel package: the only lines ``simcore.simulator.make_kernels`` rewrites.

Numba reads module globals as compile-time constants, so in a package written for a spec
whose effect is off the code under ``if EFFECT:`` is removed, not branched over. Here, in the
template itself, every effect is on.
"""
FRICTION = True
ROTATION = True
NORMAL_DAMPING = True
TANGENTIAL_DAMPING = True
GRAVITY = True
ROUGH_WALLS = True
ROTATING_WALLS = True
PERIODIC = True
ENERGY = True
