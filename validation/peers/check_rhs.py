"""Check that levee_rhs.py is levee's semi-discretisation, against the levee binary itself.

Two comparisons, both through `levee run` (no Rust code is touched):

1. **RK4, same fixed step** (`solver.method=rk4`): levee's RK4 is a deterministic function of
   its right-hand side, so re-running it here with the NumPy RHS and the same step sequence
   (levee's `solvers/src/rk4.rs`, including the shortened step that lands on an output time)
   must reproduce levee's states to round-off. This checks the RHS at every stage state
   (4 per step) to ~1e-13 relative.
2. **Tight-tolerance trajectories**: `levee run` with BDF at rtol 1e-10 / atol 1e-12 against
   scipy's BDF (same tolerances, `jac_sparsity`) on the NumPy RHS, at levee's output times;
   agreement to ~1e-7 says the two solve the same ODE. Mass conservation of both is printed.

Usage:  python3 check_rhs.py [--levee PATH] [--dx 0.02] [--workdir DIR]
Exit status 0 when both comparisons pass.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

import levee_rhs as lr


def levee_run(levee: str, out: str, sets: list[str]) -> None:
    cmd = [levee, "run", "-q", "--force", "-o", out]
    for s in sets:
        cmd += ["--set", s]
    print("$", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def rk4_like_levee(p: lr.Params, y0: np.ndarray, dt: float, t_end: float, outputs: list[float]):
    """levee's Rk4::integrate (solvers/src/rk4.rs) with the NumPy RHS; states at `outputs`."""
    y = y0.copy()
    t = 0.0
    res = {}
    nxt = 0
    while True:
        while nxt < len(outputs) and outputs[nxt] <= t:
            res[outputs[nxt]] = y.copy()
            nxt += 1
        if t >= t_end:
            break
        target = min(outputs[nxt] if nxt < len(outputs) else t_end, t_end)
        h = dt
        t_new = t + h
        if t_new >= target - 1e-12 * dt:
            h = target - t
            t_new = target
        k1 = lr.rhs(p, y)
        k2 = lr.rhs(p, y + (0.5 * h) * k1)
        k3 = lr.rhs(p, y + (0.5 * h) * k2)
        k4 = lr.rhs(p, y + h * k3)
        c = h / 6.0
        y = y + c * (k1 + 2.0 * (k2 + k3) + k4)
        t = t_new
    return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--levee", default=os.environ.get("LEVEE", "levee"))
    ap.add_argument("--dx", type=float, default=0.02)
    ap.add_argument("--workdir", default=".")
    args = ap.parse_args()
    os.makedirs(args.workdir, exist_ok=True)
    ok = True

    # --- 0. static checks of the RHS --------------------------------------------------------
    p = lr.Params(dx=args.dx)
    y0 = lr.initial_state(p)
    f0 = lr.rhs(p, y0)
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(5):
        y = y0 * (1.0 + 0.05 * rng.standard_normal(y0.size))
        f = lr.rhs(p, y)
        du = abs(f[0::2].sum()) / np.abs(f[0::2]).sum()
        dl = abs(f[1::2].sum()) / max(np.abs(f[1::2]).sum(), 1e-300)
        worst = max(worst, du, dl)
    print(f"[0] N = {p.cells}: |sum dh/dt| / sum|dh/dt| per layer at 5 random states <= {worst:.1e}")
    ok &= worst < 1e-12
    assert np.all(np.isfinite(f0))

    # --- 1. RK4 with levee's step sequence --------------------------------------------------
    factor, t_end = 0.1, 0.01
    outs = [0.002, 0.005, 0.01]
    variants = [
        [],
        ["physics.mu_s=0", "deposit.shape=parabola", "physics.alpha=3"],
        ["deposit.shape=quartic", "deposit.centre=0.7", "regularisation.film=1e-3",
         "regularisation.delta=1e-6", "physics.mu_s=0.6", "domain.half_width=5"],
    ]
    worst = 0.0
    for extra in variants:
        f_rk = os.path.join(args.workdir, "check_rk4.h5")
        levee_run(
            args.levee,
            f_rk,
            [
                f"domain.dx={args.dx}",
                f"t_end={t_end}",
                "solver.method=rk4",
                f"solver.rk4_factor={factor}",
                f"output.times=[{','.join(map(str, outs))}]",
                "output.per_decade=0",
            ]
            + extra,
        )
        pv, tt, ty, _, _, _ = lr.read_levee_file(f_rk)
        if not extra:
            assert pv == p, (pv, p)
        yv0 = lr.initial_state(pv)
        dt = factor * pv.grid_dx * pv.grid_dx / pv.alpha
        t0 = time.perf_counter()
        mine = rk4_like_levee(pv, yv0, dt, t_end, outs)
        el = time.perf_counter() - t0
        assert np.array_equal(ty[0], yv0), "initial states differ"
        print(f"[1] RK4 {extra or 'default scene'}: N = {pv.cells}, dt = {dt:.3e}, {el:.1f} s here")
        for t, row in zip(tt[1:], ty[1:]):
            y = mine[min(mine, key=lambda s: abs(s - t))]
            e = np.abs(y - row).max() / np.abs(row).max()
            eu = np.abs(y[0::2] - row[0::2]).max() / np.abs(row[0::2]).max()
            fr = lr.rhs(pv, row)
            er = np.abs(lr.rhs(pv, y) - fr).max() / np.abs(fr).max()
            print(
                f"    t = {t:.4g}: max|dy|/max|y| = {e:.2e} (h_u alone {eu:.2e}); "
                f"RHS there differs by {er:.2e} of max|RHS|"
            )
            worst = max(worst, e, eu)
    ok &= worst < 1e-12
    print(f"    -> {'PASS' if worst < 1e-12 else 'FAIL'} (need < 1e-12)")

    # --- 2. tight-tolerance trajectories ---------------------------------------------------
    t_end = 0.1
    outs = [0.01, 0.03, 0.1]
    f_bdf = os.path.join(args.workdir, "check_bdf.h5")
    levee_run(
        args.levee,
        f_bdf,
        [
            f"domain.dx={args.dx}",
            f"t_end={t_end}",
            "solver.rtol=1e-10",
            "solver.atol=1e-12",
            f"output.times=[{','.join(map(str, outs))}]",
            "output.per_decade=0",
        ],
    )
    pf, tt, ty, _, _, attrs = lr.read_levee_file(f_bdf)
    t0 = time.perf_counter()
    sol = solve_ivp(
        lambda t, y: lr.rhs(p, y),
        (0.0, t_end),
        y0,
        method="BDF",
        rtol=1e-10,
        atol=1e-12,
        jac_sparsity=lr.jac_sparsity(p),
        t_eval=tt,
    )
    el = time.perf_counter() - t0
    print(f"[2] scipy BDF rtol 1e-10 atol 1e-12: {sol.message} ({el:.1f} s, {sol.nfev} RHS)")
    m0 = lr.masses(p, y0)
    worst = 0.0
    for k, t in enumerate(tt):
        row = ty[k]
        y = sol.y[:, k]
        e = lr.rel_l1(y, row)
        eu = lr.rel_l1(y[0::2], row[0::2])
        mu = [lr.masses(p, v)[0] / m0[0] - 1.0 for v in (y, row)]
        ml = [lr.masses(p, v)[1] / m0[1] - 1.0 for v in (y, row)]
        print(
            f"    t = {t:.3g}: rel L1 state {e:.2e}, h_u {eu:.2e}; mass change "
            f"liquid {mu[0]:+.1e} (levee {mu[1]:+.1e}), grains {ml[0]:+.1e} (levee {ml[1]:+.1e})"
        )
        worst = max(worst, eu)
    ok &= worst < 1e-6
    print(f"    -> {'PASS' if worst < 1e-6 else 'FAIL'} (need h_u rel L1 < 1e-6)")
    print("ALL PASS" if ok else "SOME CHECK FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
