#!/usr/bin/env python3
"""The two KT local speeds against fine-grid references (figure-2 scene).

Reads the run files written by `levee run` (see README.md next to this script for the exact
commands) and prints, per local speed and grid: the profile L1 error over the deposit volume
(both layers, sum_j (|dh_u| + |dh_l|) dx / V) at t = 16, 1e3, 1e5 against the dx = 0.002 run
of each speed, restricted to the coarse cells by averaging (the grids nest: X = 10 and every
dx divides 0.02), and the trapped fraction (below_spill) with a Richardson estimate from the
grid sequence.

usage: compare.py DIR        (DIR holds run_<speed>_dx<dx>.h5, ref_<speed>_dx0.002.h5 and,
                              for runs written without /trajectory, prof_<speed>_dx<dx>.h5)
"""
import os
import sys

import h5py
import numpy as np

SPEEDS = ["per-layer", "spectral"]
GRIDS = [0.02, 0.01, 0.004]
REF_DX = 0.002
TIMES = [16.0, 1000.0, 100000.0]
VOLUME = 1.0  # the triangle of height 1 and half-width 1


def states(path_run, path_prof):
    """{t: (h_u, h_l)} at TIMES from a run file, with t < t_end from the profile run if the
    run file has no /trajectory."""
    out = {}
    with h5py.File(path_run, "r") as f:
        out[TIMES[-1]] = (f["final/h_u"][:], f["final/h_l"][:])
        src = f if "trajectory" in f else None
        if src is not None:
            take(src, out)
        below = dict(zip(f["diagnostics/t"][:], f["diagnostics/below_spill"][:]))
        dx = f["grid/x"].attrs["dx"]
    if len(out) < len(TIMES):
        with h5py.File(path_prof, "r") as f:
            take(f, out)
    return out, below, float(np.squeeze(dx))


def take(f, out):
    ts = f["trajectory/t"][:]
    for t in TIMES[:-1]:
        k = int(np.argmin(abs(ts - t)))
        if abs(ts[k] - t) < 1e-9 * t:
            out[t] = (f["trajectory/h_u"][k], f["trajectory/h_l"][k])


def restrict(v, r):
    return v.reshape(-1, r).mean(axis=1)


def l1_over_v(coarse, fine, dx):
    r = len(fine[0]) // len(coarse[0])
    return sum(np.abs(c - restrict(f, r)).sum() for c, f in zip(coarse, fine)) * dx / VOLUME


def bisect(g, lo, hi):
    """A root of g in [lo, hi] (ValueError if g does not change sign)."""
    if g(lo) * g(hi) > 0:
        raise ValueError("no sign change")
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if g(lo) * g(mid) <= 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def richardson(dxs, vals):
    """f(dx) = f* + C dx^p through the three finest points (exactly), and f* from the two
    finest with p = 1 and p = 2 (an error bar for the order)."""
    (h1, h2, h3), (f1, f2, f3) = dxs[-3:], vals[-3:]

    def g(p):
        return (f1 - f2) / (h1**p - h2**p) - (f2 - f3) / (h2**p - h3**p)

    try:
        p = bisect(g, 0.05, 4.0)
        c = (f2 - f3) / (h2**p - h3**p)
        fstar = f3 - c * h3**p
    except ValueError:
        p, fstar = float("nan"), float("nan")
    lin = f3 + (f3 - f2) * h3 / (h2 - h3)
    quad = f3 + (f3 - f2) * h3**2 / (h2**2 - h3**2)
    return p, fstar, lin, quad


def main(d):
    data, refs = {}, {}
    for sp in SPEEDS:
        for dx in GRIDS:
            data[sp, dx] = states(
                os.path.join(d, f"run_{sp}_dx{dx}.h5"), os.path.join(d, f"prof_{sp}_dx{dx}.h5")
            )
        refs[sp] = states(
            os.path.join(d, f"ref_{sp}_dx{REF_DX}.h5"), os.path.join(d, f"prof_{sp}_dx{REF_DX}.h5")
        )
    print("## Profile L1 error / V (both layers) against the dx = 0.002 run of each speed\n")
    print("| speed | dx | reference | " + " | ".join(f"t = {t:g}" for t in TIMES) + " |")
    print("|---|---|---|" + "---|" * len(TIMES))
    for sp in SPEEDS:
        for dx in GRIDS:
            for rs in SPEEDS:
                row = [
                    l1_over_v(data[sp, dx][0][t], refs[rs][0][t], dx) for t in TIMES
                ]
                print(f"| {sp} | {dx} | {rs} 0.002 | " + " | ".join(f"{e:.3e}" for e in row) + " |")
    print("\n| references | " + " | ".join(f"t = {t:g}" for t in TIMES) + " |")
    print("|---|" + "---|" * len(TIMES))
    row = [l1_over_v(refs["per-layer"][0][t], refs["spectral"][0][t], REF_DX) for t in TIMES]
    print("| per-layer 0.002 vs spectral 0.002 | " + " | ".join(f"{e:.3e}" for e in row) + " |")

    print("\n## Trapped fraction (below_spill)\n")
    print("| speed | t | " + " | ".join(f"dx = {dx}" for dx in GRIDS + [REF_DX]) +
          " | order p | Richardson f* | f* (p = 1) | f* (p = 2) |")
    print("|---|---|" + "---|" * (len(GRIDS) + 5))
    for t in TIMES:
        for sp in SPEEDS:
            vals = [data[sp, dx][1][t] for dx in GRIDS] + [refs[sp][1][t]]
            p, fs, lin, quad = richardson(GRIDS + [REF_DX], vals)
            print(f"| {sp} | {t:g} | " + " | ".join(f"{v:.4f}" for v in vals) +
                  f" | {p:.2f} | {fs:.4f} | {lin:.4f} | {quad:.4f} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
