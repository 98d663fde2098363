"""ringshear's DEM engine for the split-bottom ring shear cell.

Layers, each importing only those above it in this list:
``scene`` (validated frozen spec) -> ``geometry`` (wedge periodicity, walls)
-> ``neighbours`` (cell + Verlet lists) -> ``contact`` (force laws)
-> ``kernels`` (forces, integration, measurement: one package rewritten per set of effects)
-> ``simulator`` (specialises and drives them) -> ``prepare`` / ``shear``
(Python drivers: I/O, checkpoints, progress) with ``ncio`` (NetCDF schema).
"""
__version__ = "0.1.0"
