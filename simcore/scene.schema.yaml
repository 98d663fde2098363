$schema: "https://json-schema.org/draft/2020-12/schema"
title: ringshear scene
description: >
  One split-bottom ring-shear scene: geometry, material, the effects that are
  on, filling, preparation, shearing and numerics. All values in SI units.
  Closed: an unknown key is an error. Defaults are those of the paper
  (Luding, "The effect of friction on wide shear bands") and of
  shared/PHYSICS.md.
type: object
additionalProperties: false
properties:
  name:
    type: string
    pattern: "^[A-Za-z0-9_.=-]+$"
    default: scene
  geometry:
    type: object
    additionalProperties: false
    default: {}
    properties:
      R_i: {type: number, exclusiveMinimum: 0, maximum: 10.0, default: 0.0147, description: "inner (static) cylinder radius, m"}
      R_s: {type: number, exclusiveMinimum: 0, maximum: 10.0, default: 0.085, description: "radius of the bottom split, m"}
      R_o: {type: number, exclusiveMinimum: 0, maximum: 10.0, default: 0.110, description: "outer (rotating) cylinder radius, m"}
      wedge_angle_deg: {type: number, exclusiveMinimum: 0, maximum: 360, default: 90.0, description: "opening angle of the periodic wedge, degrees; 360/angle must be an integer"}
  material:
    type: object
    additionalProperties: false
    default: {}
    properties:
      density: {type: number, exclusiveMinimum: 0, maximum: 1.0e+5, default: 2000.0, description: "particle material density, kg m-3"}
      radius_min: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.5e-3, description: "smallest particle radius, m"}
      radius_max: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 1.5e-3, description: "largest particle radius, m (radii uniform in [radius_min, radius_max])"}
      k_n: {type: number, exclusiveMinimum: 0, maximum: 1.0e+9, default: 100.0, description: "normal spring stiffness, N m-1"}
      gamma_n: {type: number, minimum: 0, maximum: 1.0e+3, default: 2.0e-3, description: "normal viscous damping, kg s-1"}
      k_t: {type: number, minimum: 0, maximum: 1.0e+9, default: 12.0, description: "tangential spring stiffness, N m-1"}
      gamma_t: {type: number, minimum: 0, maximum: 1.0e+3, default: 0.5e-3, description: "tangential viscous damping, kg s-1"}
      mu: {type: number, minimum: 0, maximum: 100, default: 0.4, description: "Coulomb sliding friction coefficient, 1"}
  effects:
    type: object
    additionalProperties: false
    default: {}
    description: "physics switched on (true) or off (false); what is off is not compiled, stored or written"
    properties:
      friction: {type: boolean, default: true, description: "tangential spring-dashpot with Coulomb limit and its contact history"}
      rotation: {type: boolean, default: true, description: "particle spins and torques"}
      normal_damping: {type: boolean, default: true}
      tangential_damping: {type: boolean, default: true}
      gravity: {type: boolean, default: true}
      rough_walls: {type: boolean, default: true, description: "particles glued to the walls"}
      rotating_walls: {type: boolean, default: true, description: "outer cylinder and bottom r > R_s rotate at 2 pi f_o"}
  filling:
    type: object
    additionalProperties: false
    default: {}
    properties:
      fill_height: {type: number, exclusiveMinimum: 0, maximum: 10.0, default: 0.037, description: "target filling height H, m; sets the number of mobile particles"}
      n_mobile: {type: ["integer", "null"], minimum: 0, maximum: 100000000, description: "number of mobile particles; overrides fill_height when given"}
      packing_fraction_guess: {type: number, exclusiveMinimum: 0.3, maximum: 0.74, default: 0.62, description: "volume fraction assumed to turn fill_height into a particle number, 1"}
      wall_coverage: {type: number, minimum: 0, maximum: 0.54, default: 0.45, description: "areal fraction of each wall covered by glued particles (random sequential placement, centres on the wall surface), 1"}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 1}
  preparation:
    type: object
    additionalProperties: false
    default: {}
    properties:
      damping_factor: {type: number, minimum: 1, maximum: 1000, default: 10.0, description: "normal and tangential damping multiplied by this while settling, 1"}
      max_time: {type: number, exclusiveMinimum: 0, maximum: 1.0e+4, default: 3.0, description: "longest settling time, s"}
      ke_ratio: {type: number, exclusiveMinimum: 0, maximum: 1, default: 1.0e-3, description: "settling stops when kinetic energy < ke_ratio * elastic energy, 1"}
      dt_factor: {type: number, minimum: 0.1, maximum: 10, default: 2.0, description: "settling time step = dt_factor * numerics.dt (checked against stability_margin x the settling step limit, simcore.stability), 1"}
      stability_margin: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.5, description: "the settling step may be at most this fraction of the step at which the damped contacts' integration grows (simcore.stability.settling_step_limit), 1"}
      skin: {type: number, exclusiveMinimum: 0, maximum: 5, default: 1.0, description: "Verlet skin while settling, in units of the largest radius (particles fall fast), 1"}
      insertion_layers_gap: {type: number, minimum: 1.0, maximum: 2.0, default: 1.02, description: "nearest-neighbour distance of the FCC insertion lattice in units of the largest diameter, 1"}
  shear:
    type: object
    additionalProperties: false
    default: {}
    properties:
      f_o: {type: number, minimum: 0, maximum: 100, default: 0.01, description: "rotation frequency of the outer cylinder and outer bottom, s-1"}
      duration: {type: number, exclusiveMinimum: 0, maximum: 1.0e+5, default: 60.0, description: "shearing time, s"}
      snapshot_interval: {type: number, exclusiveMinimum: 0, maximum: 1.0e+4, default: 0.1, description: "time between snapshots, s"}
      energy_interval: {type: number, exclusiveMinimum: 0, maximum: 1.0e+4, default: 0.01, description: "time between energy records, s"}
      checkpoint_interval: {type: number, exclusiveMinimum: 0, maximum: 1.0e+5, default: 5.0, description: "simulated time between checkpoints, s"}
  numerics:
    type: object
    additionalProperties: false
    default: {}
    properties:
      dt: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 5.0e-6, description: "time step, s"}
      dt_max_fraction: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.1, description: "largest allowed dt / t_c,min (shortest contact duration), 1"}
      allow_unstable_dt: {type: boolean, default: false, description: "run even if dt exceeds dt_max_fraction * t_c,min"}
      skin: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.3, description: "Verlet skin in units of the largest radius, 1"}
      threads: {type: integer, minimum: 1, maximum: 1024, default: 1}
      reorder_every: {type: integer, minimum: 0, maximum: 100000, default: 20, description: "every this many neighbour-list rebuilds the mobile particles are sorted by cell again (memory order follows the flow; outputs stay in particle-id order); 0 = never, 1"}
      reorder_min_mobile: {type: integer, minimum: 0, maximum: 100000000, default: 4096, description: "reorder only scenes with at least this many mobile particles (smaller ones fit in cache: the order costs nothing), 1"}
