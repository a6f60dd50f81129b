"""Benchmark of labkit's numba FIRE relaxations against LAMMPS's FIRE on the same network.

    python benchmarks/bench_relax_lammps.py [--sizes 187 1000 5000] [--repeat 5]
        [--ftol 1e-4] [--fixed-iter 1000] [--lammps-python PATH] [--pair-orders kdtree sorted]

What it measures: relaxing a bonded Hertz network of identical beads in 2D
(``delta_wet = 0.22``, a hexagonal disk of M beads, every coordinate displaced by
N(0, 0.05^2) with a seeded generator and every radius shrunk by 1 %, so the
network starts out of equilibrium), with ``labkit.models.dem._kernels.fire_relax``
(``relaxation="fire"``), with ``fire_relax_fast`` (the kernel of ``relaxation="fast"``,
docs/physics.md 24: the same dynamics and stopping rules in fewer operations) and with
LAMMPS (``min_style fire``), in two modes:

* converge: until the largest per-bead force ``max_i |F_i|`` is below ``--ftol``;
* fixed: exactly ``--fixed-iter`` FIRE iterations (force tolerance 0).

It prints, per engine and M, the median over ``--repeat`` runs of the wall time of
the relaxation alone (numba compiled beforehand by a warm-up call; LAMMPS start-up,
data-file reading and the Python set-up excluded, only the ``minimize`` command timed),
the iterations and force evaluations, and the throughput in bead-iterations per second,
``M * iterations / seconds``. All engines run on one core: the numba kernels are not
parallel, LAMMPS runs as one MPI rank with ``OMP_NUM_THREADS=1`` and no ``/omp`` styles.

labkit's kernels run as labkit's solver runs them: ``fire`` on the candidate pairs in
cKDTree's order, ``fast`` on the pairs sorted by bead (``state._new_pairs``) with the
bond-to-pair map ``bond_pair``; ``--pair-orders`` adds ``fire/sorted`` and ``fast/kdtree``,
which separate the kernel from the pair order. Both start from the time step ``dt_max / 10``
(the solver's fast relaxation starts from ``dt_max`` after a warm start; here the start is
far from equilibrium, as in LAMMPS). ``fast``'s time includes its set-up (``pair_table``)
and its single energy evaluation at the end. The labkit engines are timed interleaved
(one run of each in turn, the first one rotating), so their ratios see the same load;
LAMMPS runs afterwards in its own process, so the labkit/LAMMPS ratios can drift with the
load, which the script prints (``os.getloadavg``) for each M and at the end.

Checks it prints: the LAMMPS forces and the fast kernel's force pass at the initial
configuration against labkit's ``net_forces`` (the same force field); the positions of
each labkit variant against ``fire``'s after both modes (the same trajectory: they should
agree to round-off), and at ``--check-ftol`` for each M of ``--check-sizes``; the relaxed
positions of LAMMPS against ``fire``'s and ``fast``'s (raw, and after removing the rigid
rotation about the centre of mass, which the relaxations leave free), at ``--ftol`` for
every M and at ``--check-ftol`` for each M of ``--check-sizes``.

The LAMMPS model: ``atom_style hybrid sphere bond``, unit masses, ``pair_style granular``
with ``hertz/material E=K 0 nu=1/3`` (LAMMPS's ``F = 4/3 E_eff sqrt(R_eff) d^(3/2)`` with
``1/E_eff = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j`` and ``R_eff = R_i R_j/(R_i+R_j)``, i.e.
labkit's E_bar and R_bar exactly), ``damping velocity`` with coefficient 0 and
``tangential linear_nohistory 0 0`` (no damping, no friction), the constant attraction
``F_cap`` as a bond of energy ``F_cap (|r_ij| - r0)``, once with ``bond_style lepton``
(expression ``"F_cap*r"``, Lepton's ``r`` being the bond length less r0) and once with
``bond_style table linear`` (force column ``-F_cap``; exact for a constant force),
``special_bonds lj/coul 1 1 1`` (bonded pairs keep their Hertz contact), and FIRE set up
as labkit's (``min_modify norm max integrator eulerimplicit tmax 10 delaystep 5 dtgrow 1.1
dtshrink 0.5 alpha0 0.1 alphashrink 0.99 halfstepback no initialdelay no vdfmax 0 dmax 1e6``,
initial time step ``dt_max/10``; ``norm max`` makes LAMMPS stop on the same ``max_i |F_i|``).
The two FIRE loops still differ in detail: LAMMPS mixes the velocity after the Euler kick,
labkit before it, and LAMMPS evaluates the forces once more after each velocity reset, so
iteration and evaluation counts differ a little. In the fixed mode small disks relax
fully well before the last iteration (the rest runs at round-off forces); the cost of an
iteration does not depend on that.

LAMMPS is not a labkit dependency. Install it in its own virtual environment:

    python3 -m venv /tmp/lammps_bench/venv
    /tmp/lammps_bench/venv/bin/pip install "lammps[mpi]==2025.7.22.4.0" numpy   # the version measured

The script runs the LAMMPS half with that environment's python (``--lammps-python``,
or ``$LAMMPS_PYTHON``, or ``/tmp/lammps_bench/venv/bin/python``), adding its ``lib/``
(where the ``mpich`` wheel puts ``libmpi.so.12``) to ``LD_LIBRARY_PATH``, and passes
data through ``.npz`` files in a temporary directory. Without LAMMPS it says so and
prints labkit's figures only.
"""

from __future__ import annotations

import argparse
import glob
import math
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

DELTA_WET = 0.22
NU = 1.0 / 3.0
DEFAULT_LAMMPS_PYTHON = "/tmp/lammps_bench/venv/bin/python"


# ----------------------------------------------------------------------------------------
# the test problem (labkit side)
# ----------------------------------------------------------------------------------------

def make_problem(M, perturb, shrink, seed):
    """Positions, radii, stiffnesses, bonds and FIRE time step of the perturbed disk."""
    from labkit.models.dem.packing import hexagonal_disk_count

    p = hexagonal_disk_count(M, delta_wet=DELTA_WET)
    rng = np.random.default_rng(seed)
    pos = p.positions + rng.normal(scale=perturb, size=p.positions.shape)
    R = p.radii * (1.0 - shrink)
    K = np.full(M, 4.0 / (3.0 * DELTA_WET))
    dij = np.full(len(p.bonds), DELTA_WET)
    # labkit's time step (simulate._Mechanics): k = dF/dd = 2 E_bar (R_bar d)^(1/2) at the stiffest contact
    e_bar = 1.0 / ((1.0 - NU**2) * 2.0 / K.max())
    k_max = 2.0 * e_bar * math.sqrt(R.max() / 2.0 * dij.max())
    dt_max = 0.35 / math.sqrt(6.0 * k_max)
    return dict(pos=pos, R=R, K=K, bonds=p.bonds.astype(np.int64), dij=dij, dt_max=dt_max)


def candidate_pairs(pos, R):
    from scipy.spatial import cKDTree

    return cKDTree(pos).query_pairs(2.0 * R.max() + 0.3, output_type="ndarray").astype(np.int64)


def labkit_forces(prob, pos):
    from labkit.models.dem import _kernels as kernels

    F = np.zeros_like(pos)
    B = len(prob["bonds"])
    kernels.net_forces(pos, prob["R"], prob["K"], candidate_pairs(pos, prob["R"]), prob["bonds"],
                       np.ones(B, np.uint8), prob["dij"], F)
    return F


def bead_order(pairs):
    """The candidate pairs sorted by (i, j), the order labkit's solver uses with ``relaxation="fast"``."""
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def bond_rows(pairs, bonds):
    """Row of each bond in ``pairs`` (-1 if absent): the ``bond_pair`` argument of ``fire_relax_fast``."""
    row_of = {(int(i), int(j)): p for p, (i, j) in enumerate(pairs)}  # cKDTree gives i < j
    return np.array([row_of.get((min(int(i), int(j)), max(int(i), int(j))), -1) for i, j in bonds], np.int64)


def labkit_relax(prob, pairs, ftol, max_iter, kernel="fire", bond_pair=None):
    """One FIRE relaxation from the initial positions; returns (positions, status, iterations, fmax, seconds).

    ``kernel`` is ``"fire"`` (``fire_relax``) or ``"fast"`` (``fire_relax_fast``, which needs
    ``bond_pair``). Both start from the time step ``dt_max / 10`` (``dt0_frac = 0.1``, fire's default
    and LAMMPS's set-up here; the solver's fast relaxation starts at ``dt_max`` from a warm start),
    without friction, external force, bond-gap stop (``gap_tol = 1``) or Verlet rebuild (skin 100).
    ``fire_relax_fast``'s time includes its set-up (``pair_table``) and its one energy evaluation.
    """
    from labkit.models.dem import _kernels as kernels

    pos = prob["pos"].copy()
    M, B = len(pos), len(prob["bonds"])
    intact = np.ones(B, np.uint8)
    F_ext = np.zeros((M, 2))
    ref = pos.copy()
    t0 = time.perf_counter()
    if kernel == "fire":
        status, it, fmax, _ = kernels.fire_relax(pos, prob["R"], prob["K"], pairs, prob["bonds"], intact,
                                                 prob["dij"], 0.0, ftol, 1.0, max_iter, prob["dt_max"], ref, 100.0,
                                                 F_ext, 0.1)
    else:
        status, it, fmax, _ = kernels.fire_relax_fast(pos, prob["R"], prob["K"], pairs, bond_pair, prob["bonds"],
                                                      intact, prob["dij"], 0.0, ftol, 1.0, max_iter, prob["dt_max"],
                                                      ref, 100.0, F_ext, 0.1)
    return pos, int(status), int(it), float(fmax), time.perf_counter() - t0


def labkit_forces_fast(prob, pos, pairs, bond_pair):
    """Net forces by the fast kernel's force pass (``pair_table`` + ``_forces_fast``)."""
    from labkit.models.dem import _kernels as kernels

    B = len(prob["bonds"])
    intact = np.ones(B, np.uint8)
    r_sum, c_hertz, f_bond, lone = kernels.pair_table(prob["R"], prob["K"], pairs, prob["bonds"], intact,
                                                      prob["dij"], bond_pair)
    F = np.zeros_like(pos)
    kernels._forces_fast(pos, prob["R"], pairs, r_sum, c_hertz, f_bond, prob["bonds"], prob["dij"], lone, F)
    return F


def rigid_aligned_deviation(a, b):
    """Largest |a_i - b_i| after moving b onto a by the best translation and rotation (2D Kabsch)."""
    ca, cb = a - a.mean(axis=0), b - b.mean(axis=0)
    th = math.atan2(float(np.sum(cb[:, 0] * ca[:, 1] - cb[:, 1] * ca[:, 0])), float(np.sum(cb * ca)))
    c, s = math.cos(th), math.sin(th)
    rb = cb @ np.array([[c, s], [-s, c]])
    return float(np.max(np.hypot(*(rb - ca).T))), th


# ----------------------------------------------------------------------------------------
# the LAMMPS side: run with the LAMMPS environment's python (numpy and lammps only)
# ----------------------------------------------------------------------------------------

def lammps_worker(job_path, out_path):
    """Build the network in LAMMPS and run the relaxations listed in the job file."""
    import ctypes

    from lammps import lammps

    job = np.load(job_path)
    pos, R, bonds, dij = job["pos"], job["R"], job["bonds"], job["dij"]
    E, dt_max, workdir = float(job["E"]), float(job["dt_max"]), str(job["workdir"])
    bond_style = str(job["bond_style"])
    M, B = len(R), len(bonds)
    r_bar = R[bonds[:, 0]] * R[bonds[:, 1]] / (R[bonds[:, 0]] + R[bonds[:, 1]])
    f_cap = np.sqrt(dij * r_bar)
    caps, btype = np.unique(np.round(f_cap, 14), return_inverse=True)  # one bond type per capillary force

    pad = 2.0 * R.max() + 5.0
    lo, hi = pos.min(axis=0) - pad, pos.max(axis=0) + pad
    data = os.path.join(workdir, "network.data")
    with open(data, "w") as f:
        f.write(f"bonded Hertz network, M = {M}\n\n{M} atoms\n{B} bonds\n1 atom types\n{len(caps)} bond types\n\n")
        f.write(f"{lo[0]:.17g} {hi[0]:.17g} xlo xhi\n{lo[1]:.17g} {hi[1]:.17g} ylo yhi\n-0.5 0.5 zlo zhi\n\n")
        f.write("Masses\n\n1 1.0\n\nAtoms # hybrid\n\n")
        for i in range(M):  # id type x y z diameter density molecule
            f.write(f"{i + 1} 1 {pos[i, 0]:.17g} {pos[i, 1]:.17g} 0.0 {2.0 * R[i]:.17g} 1.0 1\n")
        f.write("\nBonds\n\n")
        for b in range(B):
            f.write(f"{b + 1} {btype[b] + 1} {bonds[b, 0] + 1} {bonds[b, 1] + 1}\n")

    lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    lmp.commands_string(f"""
        units lj
        dimension 2
        boundary f f p
        atom_style hybrid sphere bond
        atom_modify map array sort 0 0
        comm_modify vel yes cutoff {2.0 * R.max() + 2.0:.17g}
        special_bonds lj/coul 1.0 1.0 1.0
        read_data {data}
        set type 1 mass 1.0
        pair_style granular
        pair_coeff * * hertz/material {E:.17g} 0.0 {NU:.17g} tangential linear_nohistory 0.0 0.0 damping velocity
        bond_style {"lepton" if bond_style == "lepton" else "table linear 1001"}
        neighbor 0.3 bin
        neigh_modify every 1 delay 0 check yes
        fix planar all enforce2d
        thermo 0
        min_style fire
        min_modify norm max integrator eulerimplicit tmax 10.0 tmin 1e-20 delaystep 5 dtgrow 1.1 &
            dtshrink 0.5 alpha0 0.1 alphashrink 0.99 halfstepback no initialdelay no vdfmax 0 dmax 1e6
    """)
    r0 = 2.0 - DELTA_WET
    if bond_style == "table":  # energy F_cap (r - r0), force -F_cap (attractive), tabulated on [0.2, 2 r0 + 2]
        table = os.path.join(workdir, "bonds.table")
        r = np.linspace(0.2, 2.0 * r0 + 2.0, 1001)
        with open(table, "w") as f:
            for t, c in enumerate(caps):
                f.write(f"CAP{t + 1}\nN {len(r)} FP 0.0 0.0\n\n")
                f.writelines(f"{n + 1} {x:.17g} {c * (x - r0):.17g} {-c:.17g}\n" for n, x in enumerate(r))
                f.write("\n")
    for t, c in enumerate(caps):
        if bond_style == "lepton":
            lmp.command(f'bond_coeff {t + 1} {r0:.17g} "{c:.17g}*r"')
        else:
            lmp.command(f"bond_coeff {t + 1} {table} CAP{t + 1}")
    x0 = (3 * M * ctypes.c_double)(*np.column_stack([pos, np.zeros(M)]).ravel())

    def reset():
        lmp.scatter_atoms("x", 1, 3, x0)
        lmp.command("reset_timestep 0")
        lmp.command(f"timestep {0.1 * dt_max:.17g}")

    def gather(name):
        return np.array(lmp.gather_atoms(name, 1, 3)).reshape(M, 3)

    reset()
    lmp.command("run 0")
    out = {"version": lmp.version(), "f0": gather("f")[:, :2]}
    reset()
    lmp.command("minimize 0.0 0.0 50 1000")  # warm-up, untimed (first-call allocations, page faults)

    for k, (ftol, max_iter, repeat) in enumerate(job["tasks"]):
        times, iters, evals, stops, fmax = [], [], [], [], []
        for r in range(int(repeat)):
            reset()
            log = os.path.join(workdir, f"min_{k}_{r}.log")
            lmp.command(f"log {log}")
            t0 = time.perf_counter()
            lmp.command(f"minimize 0.0 {ftol:.17g} {int(max_iter)} {100 * int(max_iter) + 100}")
            times.append(time.perf_counter() - t0)
            lmp.command("log none")
            iters.append(int(lmp.extract_global("ntimestep")))
            text = open(log).read()
            evals.append(int(re.findall(r"Iterations, force evaluations = \d+ (\d+)", text)[-1]))
            stops.append(re.findall(r"Stopping criterion = (.*)", text)[-1].strip())
            f = gather("f")
            fmax.append(float(np.max(np.hypot(f[:, 0], f[:, 1]))))
            if r == 0:
                out[f"x_{k}"] = gather("x")[:, :2]
        out[f"times_{k}"] = np.array(times)
        out[f"iters_{k}"] = np.array(iters)
        out[f"evals_{k}"] = np.array(evals)
        out[f"fmax_{k}"] = np.array(fmax)
        out[f"stop_{k}"] = np.array(stops)
    lmp.close()
    np.savez(out_path, **out)


# ----------------------------------------------------------------------------------------
# driver
# ----------------------------------------------------------------------------------------

def lammps_environment(python):
    """Environment for the LAMMPS python: its lib/ (libmpi) and the lammps package dir on LD_LIBRARY_PATH."""
    env = dict(os.environ)
    prefix = os.path.dirname(os.path.dirname(os.path.abspath(python)))
    dirs = [os.path.join(prefix, "lib"), *glob.glob(os.path.join(prefix, "lib", "python3*", "site-packages", "lammps"))]
    env["LD_LIBRARY_PATH"] = os.pathsep.join([*dirs, env.get("LD_LIBRARY_PATH", "")]).rstrip(os.pathsep)
    env["OMP_NUM_THREADS"] = "1"
    return env


def find_lammps(arg):
    """(python, env, version) of a working LAMMPS python module, or (None, None, reason)."""
    candidates = [arg] if arg else [c for c in (os.environ.get("LAMMPS_PYTHON"), DEFAULT_LAMMPS_PYTHON,
                                                sys.executable) if c]
    reasons = []
    for py in dict.fromkeys(candidates):
        if not os.path.exists(py):
            reasons.append(f"{py}: not found")
            continue
        env = lammps_environment(py)
        probe = ("import numpy; from lammps import lammps; "
                 "L = lammps(cmdargs=['-log', 'none', '-screen', 'none']); print(L.version()); L.close()")
        r = subprocess.run([py, "-c", probe], env=env, capture_output=True, text=True)
        if r.returncode == 0:
            return py, env, r.stdout.strip().splitlines()[-1]
        reasons.append(f"{py}: {(r.stderr.strip().splitlines() or ['exit ' + str(r.returncode)])[-1]}")
    return None, None, "; ".join(reasons)


def run_lammps(python, env, prob, tasks, workdir, bond_style):
    job, out = os.path.join(workdir, "job.npz"), os.path.join(workdir, "result.npz")
    np.savez(job, pos=prob["pos"], R=prob["R"], bonds=prob["bonds"], dij=prob["dij"], E=float(prob["K"][0]),
             dt_max=prob["dt_max"], workdir=workdir, tasks=np.array(tasks, dtype=float), bond_style=bond_style)
    r = subprocess.run([python, os.path.abspath(__file__), "--lammps-worker", job, out], env=env,
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"LAMMPS worker failed (exit {r.returncode}):\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}")
    with np.load(out) as d:
        return {k: d[k] for k in d.files}


def load():
    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def row(M, engine, iters, evals, seconds, note):
    rate = M * iters / seconds if seconds > 0 else float("nan")
    print(f"{M:>6d}  {engine:<7s} {iters:>8d} {evals:>8d} {seconds * 1e3:>11.2f} {rate:>12.3e}  {note}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[187, 1000, 5000])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--ftol", type=float, default=1e-4, help="force tolerance of the converge mode")
    ap.add_argument("--max-iter", type=int, default=1_000_000, help="iteration cap of the converge mode")
    ap.add_argument("--fixed-iter", type=int, default=1000, help="iterations of the fixed mode (0: skip it)")
    ap.add_argument("--perturb", type=float, default=0.05, help="standard deviation of the random displacement")
    ap.add_argument("--shrink", type=float, default=0.01, help="relative shrinkage of every radius")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--check-sizes", type=int, nargs="*", default=[187], help="M of the tight-tolerance check")
    ap.add_argument("--check-ftol", type=float, default=1e-10)
    ap.add_argument("--lammps-python", default=None, help="python of an environment with the lammps module")
    ap.add_argument("--lammps-bonds", nargs="+", choices=("lepton", "table"), default=["lepton", "table"],
                    help="LAMMPS bond styles for the constant attraction (each is a separate LAMMPS run)")
    ap.add_argument("--pair-orders", nargs="*", choices=("kdtree", "sorted"), default=["kdtree", "sorted"],
                    help="also time fire on sorted pairs / fast on cKDTree's order (fire and fast run always)")
    ap.add_argument("--no-lammps", action="store_true", help="labkit only")
    ap.add_argument("--lammps-worker", nargs=2, metavar=("JOB", "OUT"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.lammps_worker:
        lammps_worker(*args.lammps_worker)
        return

    import numba

    print(f"machine: {cpu_model()}, {os.cpu_count()} logical CPUs; Python {platform.python_version()}, "
          f"numpy {np.__version__}, numba {numba.__version__} (kernel not parallel: 1 thread)")
    if args.no_lammps:
        lmp_py, lmp_env, lmp_info = None, None, "--no-lammps given"
    else:
        lmp_py, lmp_env, lmp_info = find_lammps(args.lammps_python)
    if lmp_py:
        print(f"LAMMPS {lmp_info} via {lmp_py} (1 MPI rank, OMP_NUM_THREADS=1)")
    else:
        print(f"LAMMPS not available, skipping the LAMMPS part ({lmp_info}).\n"
              f"  Install it with: python3 -m venv /tmp/lammps_bench/venv && "
              f"/tmp/lammps_bench/venv/bin/pip install 'lammps[mpi]==2025.7.22.4.0' numpy")
    print(f"problem: hexagonal disk, delta_wet = {DELTA_WET}, displacement N(0, {args.perturb}^2) per coordinate "
          f"(seed {args.seed}), radii x {1 - args.shrink:g}; median of {args.repeat} runs; "
          f"rate = M * iterations / s")

    # warm-up: compile (or load) the numba kernels outside the timings
    warm = make_problem(7, args.perturb, args.shrink, args.seed)
    wpairs = candidate_pairs(warm["pos"], warm["R"])
    labkit_relax(warm, wpairs, args.ftol, 3)
    labkit_relax(warm, wpairs, args.ftol, 3, "fast", bond_rows(wpairs, warm["bonds"]))
    labkit_forces(warm, warm["pos"])
    labkit_forces_fast(warm, warm["pos"], wpairs, bond_rows(wpairs, warm["bonds"]))

    modes = [("converge", args.ftol, args.max_iter)]
    if args.fixed_iter > 0:
        modes.append(("fixed", 0.0, args.fixed_iter))
    # labkit engines: kernel x order of the candidate pairs; "fire" and "fast" are the solver's own set-ups
    # (relaxation="fire" keeps cKDTree's order, relaxation="fast" sorts the pairs by bead, state._new_pairs)
    lab_engines = {"fire": ("fire", "kdtree"), "fire/sorted": ("fire", "sorted"),
                   "fast/kdtree": ("fast", "kdtree"), "fast": ("fast", "sorted")}
    lab_engines = {k: v for k, v in lab_engines.items() if v[1] in args.pair_orders or k in ("fire", "fast")}
    engines = [*lab_engines] + ([f"LAMMPS/{b}" for b in args.lammps_bonds] if lmp_py else [])
    results, checks = {}, []
    with tempfile.TemporaryDirectory(prefix="bench_relax_lammps_") as tmp:
        for M in args.sizes:
            prob = make_problem(M, args.perturb, args.shrink, args.seed)
            t0 = time.perf_counter()
            pairs_kd = candidate_pairs(prob["pos"], prob["R"])
            t_pairs = time.perf_counter() - t0
            pairs = {"kdtree": pairs_kd, "sorted": bead_order(pairs_kd)}
            bpair = {k: bond_rows(v, prob["bonds"]) for k, v in pairs.items()}
            print(f"M = {M}: {len(prob['bonds'])} bonds, {len(pairs_kd)} candidate pairs "
                  f"(cKDTree {t_pairs * 1e3:.1f} ms, not timed); load average {load()}", flush=True)
            do_check = M in args.check_sizes
            tasks = [(ftol, it, args.repeat) for _, ftol, it in modes]
            if do_check:
                tasks.append((args.check_ftol, args.max_iter, 1))

            def relax(engine, ftol, max_iter, prob=prob, pairs=pairs, bpair=bpair):
                kernel, order = lab_engines[engine]
                return labkit_relax(prob, pairs[order], ftol, max_iter, kernel, bpair[order])

            for name, ftol, max_iter in modes:
                runs = {e: [] for e in lab_engines}
                names = list(lab_engines)
                for r in range(args.repeat):  # the engines interleaved, starting one later each round
                    for e in names[r % len(names):] + names[:r % len(names)]:
                        runs[e].append(relax(e, ftol, max_iter))
                for e, rr in runs.items():
                    status = ("converged", "max_iter", "overstretched", "rebuild")[rr[0][1]]
                    vary = sorted({x[2] for x in rr})
                    results[(name, M, e)] = dict(
                        time=statistics.median(x[4] for x in rr), tmin=min(x[4] for x in rr), iters=rr[0][2],
                        evals=rr[0][2], x=rr[0][0],
                        note=f"{status}, max|F| {rr[0][3]:.2e}" + (f" (iterations vary: {vary})" if len(vary) > 1
                                                                   else ""))
            lab_check = {e: relax(e, args.check_ftol, args.max_iter) for e in lab_engines} if do_check else None
            f_lab = labkit_forces(prob, prob["pos"])
            for e, (kernel, order) in lab_engines.items():
                if e == "fire":
                    continue
                tag = f"M = {M}, labkit {e} against labkit fire"
                if kernel == "fast":
                    f_fast = labkit_forces_fast(prob, prob["pos"], pairs[order], bpair[order])
                    checks.append(f"{tag}: initial forces, max |F_fast - F_fire| = "
                                  f"{np.max(np.abs(f_fast - f_lab)):.1e} (max |F| = {np.max(np.abs(f_lab)):.2f})")
                for name, ftol, _ in modes:
                    a, b = results[(name, M, "fire")], results[(name, M, e)]
                    what = f"max|F| < {ftol:g}" if name == "converge" else f"{args.fixed_iter} iterations"
                    checks.append(f"{tag}: {what} ({a['iters']} / {b['iters']} iterations): max |x_{e} - x_fire| "
                                  f"= {np.max(np.hypot(*(a['x'] - b['x']).T)):.1e}")
                if do_check:
                    a, b = lab_check["fire"], lab_check[e]
                    checks.append(f"{tag}: max|F| < {args.check_ftol:g} ({a[2]} / {b[2]} iterations): "
                                  f"max |x_{e} - x_fire| = {np.max(np.hypot(*(a[0] - b[0]).T)):.1e}")
            for engine in engines[len(lab_engines):]:
                bond_style = engine.split("/")[1]
                workdir = os.path.join(tmp, f"M{M}_{bond_style}")
                os.makedirs(workdir)
                try:
                    lmp = run_lammps(lmp_py, lmp_env, prob, tasks, workdir, bond_style)
                except RuntimeError as e:
                    print(f"  {engine}: {e}")
                    continue
                for k, (name, _, _) in enumerate(modes):
                    it = lmp[f"iters_{k}"]
                    vary = "" if np.all(it == it[0]) else f" (iterations vary: {sorted(set(it.tolist()))})"
                    results[(name, M, engine)] = dict(
                        time=float(np.median(lmp[f"times_{k}"])), tmin=float(np.min(lmp[f"times_{k}"])),
                        iters=int(it[0]), evals=int(lmp[f"evals_{k}"][0]),
                        note=f"{lmp[f'stop_{k}'][0]}, max|F| {lmp[f'fmax_{k}'][0]:.2e}{vary}", x=lmp[f"x_{k}"])
                tag = f"M = {M}, {engine}"
                checks.append(f"{tag}: initial forces, max |F_LAMMPS - F_labkit| = "
                              f"{np.max(np.abs(lmp['f0'] - f_lab)):.1e} (max |F| = {np.max(np.abs(f_lab)):.2f})")
                for e in ("fire", "fast"):
                    a, b = results[("converge", M, e)]["x"], results[("converge", M, engine)]["x"]
                    dev, th = rigid_aligned_deviation(a, b)
                    checks.append(f"{tag}: both relaxed to max|F| < {args.ftol:g}: max |x_LAMMPS - x_{e}| = "
                                  f"{np.max(np.hypot(*(a - b).T)):.1e} raw, {dev:.1e} less a rigid rotation of "
                                  f"{th:.1e} rad")
                if do_check:
                    k = len(modes)
                    b = lmp[f"x_{k}"]
                    f_at_b = np.max(np.hypot(*labkit_forces(prob, b).T))
                    for e in ("fire", "fast"):
                        a = lab_check[e][0]
                        dev, th = rigid_aligned_deviation(a, b)
                        checks.append(
                            f"{tag}: both relaxed to max|F| < {args.check_ftol:g} (labkit {e} {lab_check[e][2]} "
                            f"iterations, LAMMPS {int(lmp[f'iters_{k}'][0])}): max |x_LAMMPS - x_{e}| = "
                            f"{np.max(np.hypot(*(a - b).T)):.1e} raw, {dev:.1e} less a rigid rotation of {th:.1e} "
                            f"rad" + (f"; labkit's max |F| at LAMMPS's positions = {f_at_b:.1e}" if e == "fire"
                                      else ""))
                results.setdefault("version", str(lmp["version"]))

    print(f"\nload average at the end: {load()}")
    for name, ftol, max_iter in modes:
        what = (f"converge: until max|F| < {ftol:g} (cap {max_iter} iterations)" if name == "converge"
                else f"fixed: {max_iter} iterations (ftol 0)")
        print(f"\n{what}")
        print(f"{'M':>6s}  {'engine':<14s} {'iters':>7s} {'evals':>7s} {'median ms':>10s} {'min ms':>9s} "
              f"{'bead-it/s':>10s}  {'fire x':>6s}  {'fast x':>6s}  stop")
        for M in args.sizes:
            rate = {e: M * r["iters"] / r["time"] for e in engines if (r := results.get((name, M, e)))}
            for engine in engines:
                r = results.get((name, M, engine))
                if not r:
                    continue
                x_fire = "" if engine == "fire" else f"{rate['fire'] / rate[engine]:.2f}"
                x_fast = "" if engine == "fast" else f"{rate['fast'] / rate[engine]:.2f}"
                print(f"{M:>6d}  {engine:<14s} {r['iters']:>7d} {r['evals']:>7d} {r['time'] * 1e3:>10.2f} "
                      f"{r['tmin'] * 1e3:>9.2f} {rate[engine]:>10.3e}  {x_fire:>6s}  {x_fast:>6s}  {r['note']}")
    print("\n(bead-it/s from the median; 'fire x' / 'fast x' = labkit fire's / fast's bead-it/s over that "
          "engine's; 'evals' = force evaluations; fire = fire_relax on cKDTree's pair order, fast = "
          "fire_relax_fast on pairs sorted by bead, as labkit's solver runs them)")
    if checks:
        print("\nchecks (the same network in all engines):")
        for c in checks:
            print("  " + c)

if __name__ == "__main__":
    main()
