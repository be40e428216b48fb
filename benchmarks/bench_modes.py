"""Eigenproblem performance: the first 10 frequencies of a 10^4-node beam, and baselines.

Run: ``python benchmarks/bench_modes.py`` (``--quick``: fewer sizes). Prints
tables; asserts nothing. Every time is the best of ``--repeat`` runs after a
warm-up (the first call derives the forms in SymPy and generates their code).

* target: ``ms.modes`` of the simply supported beam with 10^4 nodes (library
  defaults otherwise), first 10 frequencies, at most 0.5 s in total;
* baseline in the same run: one static ``ms.solve`` of the same beam and
  nodes (what a single deflection costs);
* the solve stage against the dense ``scipy.linalg.eigh`` on the same reduced
  matrices (its ``subset_by_index`` asks for the same 10 eigenpairs), for as
  many nodes as a dense n x n pair fits (to 2000 nodes; 10^4 would need 1.6 GB
  and minutes), printed as ratios;
* the Timoshenko beam (``timoshenko-vibration``: two fields, shear and rotary
  inertia, ``shear="matching"``) with the same nodes and count, as a ratio
  to the Euler-Bernoulli solve of the same run (no target of its own);
* the accuracy of the 10 frequencies at every size (banded and dense alike),
  beside the condition estimate of K + sB: past about a thousand nodes
  round-off, not the discretisation, sets the error of the beam's lowest
  modes (cond ~ N^4).

BLAS runs on one thread here (``OPENBLAS_NUM_THREADS=1`` etc., unless set
before): on a machine shared by several jobs, BLAS threads make the dense
baseline slower and erratic (up to 100 times), which would flatter the
banded code; it does not use them.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402 (after the thread settings, which numpy reads on import)
import warnings  # noqa: E402

import numpy as np  # noqa: E402
import scipy.linalg as sla  # noqa: E402
from bench_efg import best_of  # noqa: E402 (benchmarks/ is on the path when run as a script)

import meshsym as ms  # noqa: E402
from meshsym.numeric.banded import ConditionWarning  # noqa: E402
from meshsym.numeric.efg import EFGSettings  # noqa: E402
from meshsym.numeric.efg_modes import assemble_efg_eigen  # noqa: E402
from meshsym.numeric.eigen import lowest_eigenpairs  # noqa: E402

SCENE = "simply-supported-vibration"
TIMOSHENKO = "timoshenko-vibration"
COUNT = 10
TARGET = 0.5


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer sizes")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", ConditionWarning)
    exact = ms.characteristic_equation(SCENE).values(COUNT)

    ms.modes(SCENE, count=COUNT, nodes=200)  # warm-up: forms derived, code generated
    ms.solve(SCENE, nodes=200)
    n = 10_000
    t_modes, res = best_of(lambda: ms.modes(SCENE, count=COUNT, nodes=n), args.repeat)
    t_static, _ = best_of(lambda: ms.solve(SCENE, nodes=n), args.repeat)
    print(f"ms.modes, {SCENE}, {n} nodes, first {COUNT} frequencies (best of {args.repeat})")
    verdict = "met" if t_modes <= TARGET else "MISSED"
    print(f"  total {t_modes:.3f} s (target <= {TARGET} s: {verdict})")
    stages = ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in res.seconds.items() if k != "total")
    print(f"  stages of the last run: {stages}; solver: {res.diagnostics['solver']}")
    print(f"  one static ms.solve of the same beam: {t_static:.3f} s; "
          f"modes / static = {t_modes / t_static:.2f}")  # fmt: skip
    print(f"  largest relative error of the 10: {res.errors.max():.2e}, condition estimate "
          f"{res.condition_estimate:.1e} (round-off: see below)")  # fmt: skip

    ms.modes(TIMOSHENKO, count=COUNT, nodes=200)  # warm-up
    t_tim, tim = best_of(lambda: ms.modes(TIMOSHENKO, count=COUNT, nodes=n), args.repeat)
    print(f"ms.modes, {TIMOSHENKO}, {n} nodes, first {COUNT} frequencies: {t_tim:.3f} s, "
          f"{t_tim / t_modes:.2f} x the Euler-Bernoulli beam's; largest relative error "
          f"{np.nanmax(tim.errors):.2e}, condition {tim.condition_estimate:.1e}")  # fmt: skip

    print("\nsolve stage on the same reduced matrices: banded Lanczos against dense eigh")
    print(f"BLAS threads: {os.environ['OPENBLAS_NUM_THREADS']}")
    print(f"{'nodes':>7}{'banded (s)':>12}{'dense eigh (s)':>16}{'dense/banded':>14}"
          f"{'err banded':>12}{'err dense':>11}{'cond(K+sB)':>12}")  # fmt: skip
    sizes = (250, 500, 1000, 2000) if not args.quick else (250, 1000)
    for n in (*sizes, 4000, 10_000):
        system = assemble_efg_eigen(ms.load_scene(SCENE), EFGSettings(nodes=n), "vibration")
        K, B, s = system.K, system.B, system.shift
        t_band, pairs = best_of(
            lambda K=K, B=B, s=s: lowest_eigenpairs(K, B, COUNT, s, dense=False), args.repeat
        )
        err = np.abs(np.sqrt(pairs.values) / exact - 1).max()
        if n <= 2000:
            Kd, Bd = K.toarray(), B.toarray()
            t_dense, lam = best_of(
                lambda Kd=Kd, Bd=Bd: sla.eigh(
                    Kd, Bd, subset_by_index=[0, COUNT - 1], eigvals_only=True
                ),  # fmt: skip
                max(1, args.repeat // 2),
            )
            err_dense = np.abs(np.sqrt(lam) / exact - 1).max()
            dense = f"{t_dense:>16.3f}{t_dense / t_band:>14.0f}"
            dense_err = f"{err_dense:>11.2e}"
        else:
            dense, dense_err = f"{'too large':>16}{'':>14}", f"{'':>11}"
        cond = pairs.diagnostics["condition_estimate"]
        print(f"{n:>7}{t_band:>12.4f}{dense}{err:>12.2e}{dense_err}{cond:>12.1e}")
    print("(10^4 nodes densely: two 10^4 x 10^4 matrices, 1.6 GB, and minutes of eigh)")


if __name__ == "__main__":
    main()
