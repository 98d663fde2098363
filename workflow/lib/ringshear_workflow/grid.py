"""The grid of the study: which scenes (H, mu, seed) exist, and how they group into ensembles and scaling groups.

Contract: config ``grid`` is one block ``{fill_height: [...], mu: [...], seeds: [...]}``
or a list of such blocks; the scenes are the union of every block's products
H x mu x seeds (``seeds`` defaults to ``[1]``: one packing per (H, mu), as
before there were seeds). So a config can run more seeds where the scatter
matters, e.g. the smoke profile's second seed at one height.

- ``grid(config)``: scene name -> (H, mu, seed), mu-major, then H, then seed;
- ``ensembles(config)``: ensemble name (one (H, mu)) -> its scene names, by seed;
- ``groups(config)``: scaling group (one mu) -> its ensemble names, sorted by H.
"""
from __future__ import annotations

from .errors import ConfigError
from .names import ensemble_name, mu_group, scene_name

#: packing seeds of a grid block without ``seeds`` (simcore's default filling.seed)
DEFAULT_SEEDS = (1,)


def grid_blocks(config: dict) -> list[dict]:
    """The grid as a list of blocks (a single mapping is one block)."""
    g = config["grid"]
    return list(g) if isinstance(g, list) else [g]


def grid(config: dict) -> dict[str, tuple[float, float, int]]:
    """Scene name -> (H, mu, seed) for every grid point, sorted mu-major, then H, then seed."""
    points: dict[str, tuple[float, float, int]] = {}
    cells: dict[str, tuple[float, float]] = {}
    for block in grid_blocks(config):
        for mu in block["mu"]:
            for h in block["fill_height"]:
                cell = ensemble_name(h, mu)
                if cell in cells and cells[cell] != (float(h), float(mu)):
                    raise ConfigError(
                        f"grid: (fill_height={h!r}, mu={mu!r}) and {cells[cell]!r} both give the name {cell}; "
                        "allowed: values distinct after rounding to 6 decimals")
                cells[cell] = (float(h), float(mu))
                for seed in block.get("seeds", DEFAULT_SEEDS):
                    points[scene_name(h, mu, seed)] = (float(h), float(mu), int(seed))
    order = sorted(points, key=lambda n: (points[n][1], points[n][0], points[n][2]))
    return {n: points[n] for n in order}


def scene_names(config: dict) -> list[str]:
    return list(grid(config))


def ensembles(config: dict) -> dict[str, list[str]]:
    """Ensemble name (``H0.02_mu0.4``) -> its scene names (one per seed, by seed), in grid order."""
    out: dict[str, list[str]] = {}
    for name, (h, mu, _seed) in grid(config).items():
        out.setdefault(ensemble_name(h, mu), []).append(name)
    return out


def ensemble_names(config: dict) -> list[str]:
    return list(ensembles(config))


def ensemble_point(config: dict, ensemble: str) -> tuple[float, float]:
    """(H, mu) of one ensemble."""
    scenes = ensembles(config).get(ensemble)
    if not scenes:
        raise ConfigError(f"ensemble {ensemble!r}: not on the grid; allowed: {', '.join(ensembles(config))}")
    h, mu, _ = grid(config)[scenes[0]]
    return h, mu


def seeds_of(config: dict, ensemble: str) -> list[int]:
    """The packing seeds of one ensemble, ascending."""
    g = grid(config)
    return [g[n][2] for n in ensembles(config)[ensemble]]


def first_scene(config: dict, ensemble: str) -> str:
    """The scene of an ensemble's lowest seed (the one whose snapshots Fig. 1 draws)."""
    return ensembles(config)[ensemble][0]


def groups(config: dict) -> dict[str, list[str]]:
    """Scaling group (``mu0.4``) -> its ensemble names, sorted by H."""
    out: dict[str, dict[str, float]] = {}
    for h, mu, _seed in grid(config).values():
        out.setdefault(mu_group(mu), {})[ensemble_name(h, mu)] = h
    return {g: sorted(members, key=members.get) for g, members in out.items()}


def group_fill_heights(config: dict, group: str) -> list[float]:
    """The nominal fill heights of one group, in the order of ``groups(config)[group]``, m."""
    return [ensemble_point(config, n)[0] for n in groups(config)[group]]
