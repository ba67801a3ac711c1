"""Shared command line, bookkeeping and CSV output of the peer scripts."""

from __future__ import annotations

import argparse
import csv
import os
import platform
import time

import numpy as np

import levee_rhs as lr

#: Columns of the results CSV (one row per solver, checkpoint time and grid).
FIELDS = [
    "solver",
    "linear_solver",
    "dx",
    "cells",
    "rtol",
    "atol",
    "t_target",
    "t_reached",
    "finished",
    "wall_s",
    "cpu_s",
    "steps",
    "rhs_evals_total",
    "rhs_evals_solver",
    "jac_evals",
    "lu_or_setups",
    "err_rel_l1_state",
    "err_rel_l1_h_u",
    "mass_change_u",
    "mass_change_l",
    "reference",
    "host",
    "date_utc",
]


def parser(description: str) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--dx", type=float, default=0.02, help="grid spacing (N = round(2X/dx))")
    ap.add_argument("--t-end", type=float, default=1e5, help="final time")
    ap.add_argument(
        "--checkpoints",
        default="1000",
        help="comma-separated intermediate times also reported (default 1000)",
    )
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--atol", type=float, default=1e-8)
    ap.add_argument("--cap", type=float, default=1200.0, help="wall-time cap in seconds")
    ap.add_argument(
        "--ref",
        default=None,
        help="levee HDF5 reference with trajectory rows at the checkpoint/final times "
        "(its scene also fixes the parameters); without it errors are left blank",
    )
    ap.add_argument("--csv", default=None, help="append the result rows to this CSV")
    return ap


def setup(args) -> tuple[lr.Params, dict[float, np.ndarray]]:
    """Parameters (from the reference file when given) and reference states by time."""
    refs: dict[float, np.ndarray] = {}
    if args.ref:
        p, tt, ty, ft, fy, _ = lr.read_levee_file(args.ref)
        if abs(p.grid_dx - 2.0 * p.X / round(2.0 * p.X / args.dx)) > 1e-12:
            raise SystemExit(f"--dx {args.dx} does not match the reference grid dx {p.grid_dx}")
        for t, y in zip(tt, ty):
            refs[float(t)] = y
        refs[float(ft)] = fy
    else:
        p = lr.Params(dx=args.dx)
    return p, refs


def checkpoints(args) -> list[float]:
    cps = [float(c) for c in args.checkpoints.split(",") if c.strip()]
    return sorted(c for c in cps if 0.0 < c < args.t_end) + [args.t_end]


class Clock:
    """Wall and CPU time since construction, and a progress line every `every` seconds."""

    def __init__(self, every: float = 60.0):
        self.w0 = time.perf_counter()
        self.c0 = time.process_time()
        self.every = every
        self.next = every

    def wall(self) -> float:
        return time.perf_counter() - self.w0

    def cpu(self) -> float:
        return time.process_time() - self.c0

    def progress(self, t: float, steps: int, extra: str = "") -> None:
        w = self.wall()
        if w >= self.next:
            self.next += self.every
            print(f"  [{w:7.0f} s wall, {self.cpu():7.0f} s CPU] t = {t:.4e}, {steps} steps {extra}",
                  flush=True)


class CountingRhs:
    """The NumPy RHS with a call counter."""

    def __init__(self, p: lr.Params):
        self.p = p
        self.calls = 0

    def __call__(self, y, out=None):
        self.calls += 1
        return lr.rhs(self.p, y, out)


def row(
    args,
    p: lr.Params,
    refs,
    y0,
    *,
    solver: str,
    linear_solver: str,
    t_target: float,
    t_reached: float,
    y: np.ndarray,
    wall: float,
    cpu: float,
    steps: int,
    rhs_total: int,
    rhs_solver,
    jac: int,
    lu,
) -> dict:
    finished = abs(t_reached - t_target) <= 1e-9 * t_target
    err = err_u = ""
    ref = refs.get(t_target) if finished else None
    if ref is None and finished:
        close = [t for t in refs if abs(t - t_target) <= 1e-9 * t_target]
        ref = refs[close[0]] if close else None
    if ref is not None:
        err = f"{lr.rel_l1(y, ref):.3e}"
        err_u = f"{lr.rel_l1(y[0::2], ref[0::2]):.3e}"
    m0 = lr.masses(p, y0)
    m = lr.masses(p, y)
    return {
        "solver": solver,
        "linear_solver": linear_solver,
        "dx": f"{p.grid_dx:g}",
        "cells": p.cells,
        "rtol": f"{args.rtol:g}",
        "atol": f"{args.atol:g}",
        "t_target": f"{t_target:g}",
        "t_reached": f"{t_reached:.6g}",
        "finished": int(finished),
        "wall_s": f"{wall:.2f}",
        "cpu_s": f"{cpu:.2f}",
        "steps": steps,
        "rhs_evals_total": rhs_total,
        "rhs_evals_solver": rhs_solver,
        "jac_evals": jac,
        "lu_or_setups": lu,
        "err_rel_l1_state": err,
        "err_rel_l1_h_u": err_u,
        "mass_change_u": f"{m[0] / m0[0] - 1.0:+.2e}",
        "mass_change_l": f"{m[1] / m0[1] - 1.0:+.2e}",
        "reference": os.path.basename(args.ref) if args.ref else "",
        "host": platform.node(),
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def emit(args, rows: list[dict]) -> None:
    for r in rows:
        print(
            f"{r['solver']} dx={r['dx']} t={r['t_target']}: "
            + ("finished" if r["finished"] else f"DID NOT FINISH, reached t = {r['t_reached']}")
            + f" after {r['wall_s']} s wall ({r['cpu_s']} s CPU); {r['steps']} steps, {r['rhs_evals_total']} RHS "
            f"({r['rhs_evals_solver']} outside the Jacobian), {r['jac_evals']} Jacobians, "
            f"{r['lu_or_setups']} LU; rel L1 error {r['err_rel_l1_state'] or '-'} "
            f"(h_u {r['err_rel_l1_h_u'] or '-'}); mass change {r['mass_change_u']} / "
            f"{r['mass_change_l']}",
            flush=True,
        )
    if args.csv:
        new = not os.path.exists(args.csv)
        with open(args.csv, "a", newline="") as f:
            w = csv.DictWriter(f, fieldnames=FIELDS)
            if new:
                w.writeheader()
            w.writerows(rows)
