"""ringshear vs LAMMPS (GRANULAR package): throughput on the same settled packing, and a physics cross-check.

Usage:  .venv/bin/python benchmarks/bench_vs_lammps.py [--packing PATH] [--steps 2000] [--repeats 3]
        .venv/bin/python benchmarks/bench_vs_lammps.py --quick     # small packing, few steps: does it all work?
Needs `lmp` (Debian: apt-get install lammps, 29 Sep 2021 release; installed with apt-get when missing and run as
root, unless --no-install); `mpirun` for the 2-rank rows.

What is compared (walls at rest, f_o = 0, in both codes; no shearing):
- The settled packing (default: bench_engine's paper-size packing, benchmarks/results/packing_bench_paper.nc)
  is written as a LAMMPS data file (atom_style sphere: id type diameter density x y z, velocities 0).
  Types: 1 mobile, 2..5 glued = ringshear glued group + 1 (inner, outer, bottom static, bottom
  "rotating", here at rest). Glued atoms are not integrated (nve/sphere and gravity on group mobile
  only), have zero velocity, and glued-glued pairs are excluded from the neighbour list. They get
  density 1e6 x 2000 kg/m3: only LAMMPS' effective mass m_i m_j/(m_i + m_j) sees it, which becomes m_i,
  as for a wall (fix freeze would do the same but zeroes their forces, which the cross-check needs).
- Contact law, LAMMPS `units si`: pair_style gran/hooke/history Kn Kt gamma_n gamma_t xmu 1 limit_damping
  (limit_damping clamps the normal force at >= 0 like ringshear), fix wall/gran hooke/history (same
  numbers; this LAMMPS release has no limit_damping for walls) for the cylinders (zcylinder R_i,
  particles outside; zcylinder R_o, inside) and the bottom (zplane 0 NULL).
  * Kn = k_n = 100 N/m and Kt = k_t = 12 N/m: both are springs (force/distance), Kt on the accumulated
    shear displacement, exactly ringshear's convention; no conversion.
  * gamma: LAMMPS' damping force is m_eff * gamma * v (gamma in 1/s), ringshear's is gamma * v (kg/s).
    We divide by m_ref = the reduced mass of a pair of two mean-size (1 mm radius) spheres,
    m_ref = m(1 mm)/2 = 4.19e-6 kg: gamma_n = 2e-3/m_ref = 477 1/s, gamma_t = 0.5e-3/m_ref = 119 1/s.
    Effect: a LAMMPS pair of radii a_i, a_j is damped m_eff/m_ref times as strongly as in ringshear
    (1/8 for two 0.5 mm spheres, 27/8 for two 1.5 mm ones), a wall/glued contact m_i/m_ref times
    (2 for a 1 mm sphere). Only the 1 mm pair has the same restitution (e_n = 0.86) in both codes.
  * xmu = mu, dampflag = 1 (tangential damping on). mu = 0 runs use xmu = 0 with hooke/history (history
    still stored and updated) and pair gran/hooke (no history: LAMMPS' cheapest frictionless variant).
    ringshear with mu = 0 compiles out friction, tangential damping and rotation.
- LAMMPS has no periodic wedge: the box bounds the quarter ring and the seam planes x = 0 and y = 0 are
  flat walls (fix wall/reflect on the centres, mobile atoms only). Granular walls there would overlap
  every particle that straddles the periodic seam by up to a_max (forces ~ k_n a = 0.15 N, 2000 x a
  weight) and blow the packing apart. Boundaries are fixed (f f f).
- Numerics: timestep 5e-6 s, velocity Verlet (nve/sphere, I = 2/5 m a^2), gravity 9.81 along -z,
  neighbour skin = ringshear's 0.3 a_max = 0.45 mm, neigh_modify delay 0 every 1 check yes (LAMMPS
  rebuilds at a displacement of skin/2, ringshear at 0.4 skin), comm_modify vel yes, 1 OpenMP thread.
- Timing: each variant is one LAMMPS process: run 200 (warm-up), then `run N` x repeats; from each
  "Loop time of X on P procs for N steps with M atoms": particle-steps/s = M N / X (M counts the glued
  atoms, as bench_engine does). 1 MPI rank, and 2 (mpirun -np 2 --bind-to none) when mpirun exists.
  ringshear: Simulator(scene, state, omega=0.0, threads=T), T = 1, 2, sim.run(200) warm-up, then the
  median over repeats of sim.run(N). Both codes time only the stepping (no setup, no output).
  The ratio column is ringshear / that LAMMPS row at the same mu and the same core count.
- Cross-check (mu = 0, and mu = 0.4, the packing's own friction; N steps from the packing, 1 core,
  gran/hooke/history in LAMMPS): at t = 0 (same positions: checks the conversion) and after N steps,
  the mean contact number per mobile particle (particle + glued partners; LAMMPS compute contact/atom;
  also ringshear's contacts across the periodic seam, which LAMMPS cannot have), wall contacts per mobile
  particle (cylinders + bottom, from the centres), and the upward force of the bottom on the packing = bottom
  glued particles (-sum f_z of glued groups 3, 4; LAMMPS compute reduce sum fz) + the plane
  (sum over z < a of each code's own law: k_n (a - z) - damping * v_z, ringshear clamped at >= 0),
  also as a fraction of the packing's weight. The packing was settled with mu = 0.4, so at mu = 0 it is
  not static: it rearranges (contacts drop by ~20 % in 300 steps in either code) and the N-step values of
  the two codes drift apart through this transient. At mu = 0.4 both codes start with empty tangential
  springs (the packing file stores none), so it relaxes too (quick packing: -13 % contacts in 300 steps).
  The t = 0 columns must agree up to the seam contacts and the damping convention.
"""
from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))

from simcore.threads import use_thread_environment  # noqa: E402

use_thread_environment()  # the engine's thread environment, as in every job (simcore.threads)
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_engine import PAPER_SCENE, median_rate, packing  # noqa: E402
from simcore.geometry import GRAVITY_ACCELERATION  # noqa: E402
from simcore.prepare import load_packing  # noqa: E402
from simcore.scene import scene_from_json  # noqa: E402
from simcore.spheres import sphere_mass  # noqa: E402
from simcore.simulator import Simulator  # noqa: E402

QUICK_SCENE = {"name": "lammps_quick", "geometry": {"R_i": 0.01, "R_s": 0.022, "R_o": 0.03},
               "filling": {"n_mobile": 2000, "seed": 3}, "preparation": {"max_time": 0.3},
               "numerics": {"threads": 2}}
GLUED_DENSITY_FACTOR = 1e6
LOOP_RE = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def lammps_coefficients(scene) -> dict:
    """LAMMPS `units si` gran/hooke coefficients for the scene's material (see module docstring)."""
    m = scene.material
    a_ref = 0.5 * (m.radius_min + m.radius_max)
    m_ref = 0.5 * sphere_mass(a_ref, m.density)
    return {"Kn": m.k_n, "Kt": m.k_t, "gn": m.gamma_n / m_ref, "gt": m.gamma_t / m_ref, "m_ref": m_ref,
            "a_ref": a_ref}


def write_data(state, path: Path, density: float) -> None:
    """LAMMPS data file (atom_style sphere) of a ringshear State; box bounds the quarter ring."""
    a_max = float(state.radius.max())
    lo = state.pos.min(axis=0) - 2 * a_max
    hi = state.pos.max(axis=0) + 2 * a_max
    lo[:2] = np.minimum(lo[:2], -2 * a_max)
    hi[2] += max(0.5 * hi[2], 0.01)  # room above the free surface
    rho = np.where(state.glued == 0, density, density * GLUED_DENSITY_FACTOR)
    types = state.glued.astype(int) + 1
    lines = ["ringshear packing for bench_vs_lammps", "", f"{state.n} atoms", "5 atom types", ""]
    lines += [f"{lo[d]:.9g} {hi[d]:.9g} {a}lo {a}hi" for d, a in enumerate("xyz")]
    lines += ["", "Atoms # sphere", ""]
    lines += [f"{i + 1} {types[i]} {2 * state.radius[i]:.12g} {rho[i]:.9g} {p[0]:.12g} {p[1]:.12g} {p[2]:.12g}"
              for i, p in enumerate(state.pos)]
    spin = state.spin if state.spin.shape[0] == state.n else np.zeros((state.n, 3))
    lines += ["", "Velocities", ""]  # sphere: id vx vy vz wx wy wz (the packing's residual motion)
    lines += [f"{i + 1} " + " ".join(f"{v:.12g}" for v in (*state.vel[i], *spin[i])) for i in range(state.n)]
    path.write_text("\n".join(lines) + "\n")


def write_input(path: Path, data: Path, scene, mu: float, history: bool, steps: int, repeats: int,
                check: bool) -> None:
    """LAMMPS input: timing (warm-up + repeats x run steps) or the cross-check (computes, one run)."""
    c, g = lammps_coefficients(scene), scene.geometry
    style = "hooke/history" if history else "hooke"
    law = f"{c['Kn']:.9g} {c['Kt']:.9g} {c['gn']:.9g} {c['gt']:.9g} {mu:.9g} 1"
    skin = scene.numerics.skin * scene.material.radius_max
    s = f"""units si
atom_style sphere
boundary f f f
comm_modify vel yes
read_data {data}
group mobile type 1
group glued type 2 3 4 5
group bottom type 4 5
neighbor {skin:.9g} bin
neigh_modify delay 0 every 1 check yes exclude group glued glued
pair_style gran/{style} {law} limit_damping
pair_coeff * *
fix integrate mobile nve/sphere
fix gravity mobile gravity 9.81 vector 0 0 -1
fix inner mobile wall/gran {style} {law} zcylinder {g.R_i:.9g}
fix outer mobile wall/gran {style} {law} zcylinder {g.R_o:.9g}
fix floor mobile wall/gran {style} {law} zplane 0.0 NULL
fix seam mobile wall/reflect xlo 0.0 ylo 0.0
timestep {scene.numerics.dt:.9g}
"""
    if check:
        s += f"""compute cn all contact/atom
compute rad all property/atom radius
variable rxy atom sqrt(x*x+y*y)
variable wc atom (z<c_rad)+((v_rxy-{g.R_i:.9g})<c_rad)+(({g.R_o:.9g}-v_rxy)<c_rad)
variable fpl atom (z<c_rad)*({c['Kn']:.9g}*(c_rad-z)-mass*{c['gn']:.9g}*vz)
compute cn_mean mobile reduce ave c_cn
compute wc_mean mobile reduce ave v_wc
compute fz_bottom bottom reduce sum fz
compute f_plane mobile reduce sum v_fpl
thermo_style custom step atoms c_cn_mean c_wc_mean c_fz_bottom c_f_plane
thermo_modify format float %.12g
thermo {steps}
run {steps}
"""
    else:
        s += "thermo_style custom step atoms\nthermo 0\nrun 200\n" + f"run {steps}\n" * repeats
    path.write_text(s)


def run_lammps(inp: Path, ranks: int, timeout: float = 3600) -> str:
    """Run LAMMPS on ``inp``; returns its log text (raises with the log's tail on failure)."""
    log = inp.with_suffix(f".np{ranks}.log")
    cmd = [shutil.which("lmp"), "-in", str(inp), "-log", str(log), "-screen", "none"]
    if ranks > 1:
        cmd = [shutil.which("mpirun"), "-np", str(ranks), "--bind-to", "none", "--oversubscribe"] + cmd
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OMPI_ALLOW_RUN_AS_ROOT": "1",
           "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1", "OMPI_MCA_rmaps_base_oversubscribe": "1"}
    res = subprocess.run(cmd, cwd=inp.parent, env=env, capture_output=True, text=True, timeout=timeout)
    text = log.read_text() if log.exists() else ""
    if res.returncode != 0 or "ERROR" in text:
        tail = "\n".join((text + res.stdout + res.stderr).splitlines()[-15:])
        raise RuntimeError(f"LAMMPS failed ({' '.join(cmd)}):\n{tail}")
    return text


def lammps_rate(text: str) -> tuple[float, float]:
    """(median particle-steps/s over the timed runs, mean list entries per atom) from a timing log."""
    loops = [(float(x), int(p), int(n), int(m)) for x, p, n, m in LOOP_RE.findall(text)][1:]  # [0]: warm-up
    neighs = re.findall(r"Ave neighs/atom = ([0-9.eE+-]+)", text)
    return statistics.median(m * n / x for x, _, n, m in loops), float(neighs[-1]) if neighs else math.nan


def lammps_check(text: str) -> tuple[dict, dict]:
    """First and last thermo lines of the cross-check run -> its quantities (upward bottom forces, N)."""
    head = text.index("Step Atoms c_cn_mean")
    rows = [ln.split() for ln in text[head:text.index("Loop time", head)].splitlines()[1:] if ln.strip()]

    def parse(row):
        _, _, cn, wc, fzb, fpl = (float(v) for v in row)
        return {"contacts": cn, "seam": 0.0, "wall_contacts": wc, "F_glued": -fzb, "F_plane": fpl}
    return parse(rows[0]), parse(rows[-1])


def ring_scene(attrs: dict, mu: float, threads: int):
    return scene_from_json(attrs["scene"]).replace(material={"mu": mu}, numerics={"threads": threads})


def ringshear_rate(path: Path, mu: float, threads: int, steps: int, repeats: int) -> tuple[float, float]:
    """(median particle-steps/s of sim.run(steps) after a 200-step warm-up, list entries per particle)."""
    state, attrs = load_packing(path)
    sim = Simulator(ring_scene(attrs, mu, threads), state, omega=0.0, threads=threads)
    return median_rate(sim, steps, repeats), sim.nbr.size / state.n


def seam_contacts(sim) -> float:
    """Contacts per mobile particle that cross ringshear's periodic seam (LAMMPS has a flat wall there)."""
    state, theta = sim.state, sim.scene.geometry.wedge_angle
    i = np.repeat(np.arange(state.n), np.diff(sim.start))
    j, sh = sim.nbr, sim.shift.astype(float)
    c, s = np.cos(sh * theta), np.sin(sh * theta)
    x, y = state.pos[j, 0], state.pos[j, 1]
    pj = np.stack([c * x - s * y, s * x + c * y, state.pos[j, 2]], 1)
    touch = (sh != 0) & (np.linalg.norm(state.pos[i] - pj, axis=1) < state.radius[i] + state.radius[j])
    return float(np.sum(touch * ((i < state.n_mobile).astype(int) + (j < state.n_mobile)))) / state.n_mobile


def ring_quantities(sim) -> dict:
    state, mat = sim.state, sim.scene.material
    nm = state.n_mobile
    rec = sim.snapshot_record()
    a, z, vz = state.radius[:nm], state.pos[:nm, 2], state.vel[:nm, 2]
    f = mat.k_n * (a - z) - mat.gamma_n * vz
    return {"contacts": float(np.mean(rec["contacts_particle"][:nm])), "seam": seam_contacts(sim),
            "wall_contacts": float(np.mean(rec["contacts_wall"][:nm])),
            "F_glued": -float(sim.force[nm:][state.glued[nm:] >= 3, 2].sum()),
            "F_plane": float(np.sum(np.where((z < a) & (f > 0), f, 0.0)))}


def ringshear_check(path: Path, steps: int, mu: float) -> tuple[dict, dict]:
    """The cross-check quantities of ringshear at t = 0 and after ``steps`` steps (walls at rest)."""
    state, attrs = load_packing(path)
    sim = Simulator(ring_scene(attrs, mu, 1), state, omega=0.0, threads=1)
    first = ring_quantities(sim)
    sim.run(steps)
    return first, ring_quantities(sim)


def install_lammps() -> None:
    """Install Debian's lammps (lmp, and openmpi's mpirun) with apt-get when run as root on Debian/Ubuntu."""
    apt = shutil.which("apt-get")
    if apt is None or os.geteuid() != 0:
        print("bench_vs_lammps: `lmp` is missing and cannot be installed here (needs root and apt-get)", flush=True)
        return
    print("bench_vs_lammps: `lmp` is missing: apt-get install --no-install-recommends lammps", flush=True)
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    for cmd in ([apt, "update", "-qq"], [apt, "install", "-y", "-qq", "--no-install-recommends", "lammps"]):
        res = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if res.returncode != 0:
            print(f"bench_vs_lammps: {' '.join(cmd[1:])} failed ({res.returncode}): {res.stderr.strip()[-500:]}",
                  flush=True)
            return


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--packing", type=Path, help="settled packing (.nc); default: bench_engine's paper-size one")
    ap.add_argument("--steps", type=int, default=2000, help="time steps per timed repeat and for the check")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="small packing (2000 mobile), 300 steps, 1 repeat")
    ap.add_argument("--no-install", action="store_true", help="do not apt-get install lammps when lmp is missing")
    args = ap.parse_args(argv)
    if shutil.which("lmp") is None and not args.no_install:
        install_lammps()
    if shutil.which("lmp") is None:
        sys.exit("bench_vs_lammps: no `lmp` on PATH (Debian: apt-get install --no-install-recommends lammps)")
    if args.quick:
        args.steps, args.repeats = 300, 1
    path = args.packing or packing(QUICK_SCENE if args.quick else PAPER_SCENE)
    load0 = os.getloadavg()
    state, attrs = load_packing(path)
    scene = ring_scene(attrs, 0.4, 1)
    c = lammps_coefficients(scene)
    work = RESULTS / "lammps"
    work.mkdir(parents=True, exist_ok=True)
    data = work / f"{path.stem}.data"
    write_data(state, data, scene.material.density)
    weight = float(state.mass[: state.n_mobile].sum()) * GRAVITY_ACCELERATION
    print(f"packing {path.name}: {state.n_mobile} mobile + {state.n_glued} glued = {state.n} particles; "
          f"{args.repeats} x {args.steps} steps; load average before {load0[0]:.2f} on {os.cpu_count()} cores",
          flush=True)
    print(f"LAMMPS units si: Kn = {c['Kn']:g} N/m, Kt = {c['Kt']:g} N/m, gamma_n = {c['gn']:.4g} 1/s, "
          f"gamma_t = {c['gt']:.4g} 1/s (ringshear's kg/s divided by m_ref = {c['m_ref']:.4g} kg, the reduced "
          f"mass of two {c['a_ref'] * 1e3:g} mm spheres)", flush=True)

    cores = [1, 2] if shutil.which("mpirun") else [1]
    rows = []  # (code, variant, mu, cores, rate, list entries per particle)
    for mu in (0.4, 0.0):
        for t in cores:
            rate, nb = ringshear_rate(path, mu, t, args.steps, args.repeats)
            rows.append(("ringshear", "wedge, periodic seam", mu, t, rate, nb))
            print(f"  ringshear mu={mu} threads={t}: {rate:.3g} particle-steps/s", flush=True)
    variants = [(0.4, True, "gran/hooke/history"), (0.0, True, "gran/hooke/history xmu=0"),
                (0.0, False, "gran/hooke (no history)")]
    for k, (mu, history, label) in enumerate(variants):
        inp = work / f"{path.stem}.timing{k}.in"
        write_input(inp, data, scene, mu, history, args.steps, args.repeats, check=False)
        for p in cores:
            rate, nb = lammps_rate(run_lammps(inp, p))
            rows.append(("LAMMPS", label, mu, p, rate, nb))
            print(f"  LAMMPS {label} ranks={p}: {rate:.3g} particle-steps/s", flush=True)

    checks = {}
    for mu in (0.0, 0.4):
        inp = work / f"{path.stem}.check_mu{mu}.in"
        write_input(inp, data, scene, mu, True, args.steps, 1, check=True)
        checks[mu] = (*ringshear_check(path, args.steps, mu), *lammps_check(run_lammps(inp, 1)))
    load1 = os.getloadavg()

    ring_rate = {(r[2], r[3]): r[4] for r in rows if r[0] == "ringshear"}
    print(f"\nThroughput, walls at rest (f_o = 0), medians of {args.repeats} x {args.steps} steps, "
          f"N = {state.n} particles{' [--quick: small packing, noisy]' if args.quick else ''}")
    print(f"{'code':<10} {'variant':<26} {'mu':>4} {'cores':>5} {'particle-steps/s':>17} "
          f"{'ringshear/LAMMPS':>16} {'list/particle':>13}")
    for code, label, mu, p, rate, nb in rows:
        ratio = f"{ring_rate[(mu, p)] / rate:16.2f}" if code == "LAMMPS" else f"{'':16}"
        print(f"{code:<10} {label:<26} {mu:>4} {p:>5} {rate:>17.3e} {ratio} {nb:>13.2f}")
    print("(cores: ringshear numba threads / LAMMPS MPI ranks; list/particle: neighbour-list entries per "
          "particle, half lists, LAMMPS 'Ave neighs/atom')")
    print(f"\nPhysics cross-check: walls at rest, 1 core, gran/hooke/history; t = 0 (same positions) and "
          f"after {args.steps} steps")
    names = {"contacts": "particle contacts per mobile particle", "seam": "  of which across the periodic seam",
             "wall_contacts": "wall contacts per mobile particle", "F_glued": "bottom glued particles: F_up, N",
             "F_plane": "bottom plane: F_up, N", "F_bottom": "bottom total (glued + plane), N",
             "ratio": "bottom total / weight of the packing"}
    for mu, (ring0, ring, lam0, lam) in checks.items():
        print(f"{'mu = ' + str(mu):<42} {'ring t=0':>9} {'LAMMPS t=0':>10} {'ringshear':>10} {'LAMMPS':>10} "
              f"{'rel.diff':>8}")
        for q in (ring0, lam0, ring, lam):
            q["F_bottom"] = q["F_glued"] + q["F_plane"]
            q["ratio"] = q["F_bottom"] / weight
        for key, name in names.items():
            rel = f"{(lam[key] - ring[key]) / ring[key]:>+8.1%}" if key != "seam" and ring[key] else ""
            print(f"  {name:<40} {ring0[key]:>9.4g} {lam0[key]:>10.4g} {ring[key]:>10.4g} {lam[key]:>10.4g} {rel}")
    print(f"load average before/after: {load0[0]:.2f} / {load1[0]:.2f} (1 min), "
          f"{load0[1]:.2f} / {load1[1]:.2f} (5 min); LAMMPS files under {work.relative_to(ROOT)}/")


if __name__ == "__main__":
    main()
