#!/usr/bin/env python3
"""Where a run's discretisation error lives: a coarse levee run file against a finer one of
the same scene (BENCHMARKS.md, "Where the error lives").

The finer run's output cells are remapped onto the coarser run's by exact overlap (cell
averages of the piecewise-constant fine profile; plain pair averages when the grids nest, so
the grids need not nest: N = 1900 against 8000 works), and at each time the L1 difference of both
layers over the deposit volume is reported with the fewest cells that hold half and 90 % of
it, the |x| of the largest cell errors, and its share per 0.25 of |x| (shares below 2 %
omitted).

    python3 cell_error.py COARSE.h5 FINE.h5 [T ...]      # default T: 16 1000 100000
"""
import sys

import h5py
import numpy as np


def profile(f, t):
    times = f["trajectory/t"][:]
    i = int(np.argmin(np.abs(times - t)))
    if abs(times[i] - t) > 1e-9 * max(1.0, t):
        sys.exit(f"{f.filename}: no output at t = {t}")
    return f["trajectory/h_u"][i, :], f["trajectory/h_l"][i, :]


def edges(x):
    """Cell edges of a uniform output grid from its centres."""
    d = x[1] - x[0]
    return np.concatenate([x - 0.5 * d, [x[-1] + 0.5 * d]])


def remap(fine, xf, xc):
    """Averages over the cells of centres `xc` of the piecewise-constant profile `fine` on the
    cells of centres `xf` (both uniform, covering the same interval)."""
    ef, ec = edges(xf), edges(xc)
    cum = np.concatenate([[0.0], np.cumsum(fine * np.diff(ef))])
    return np.diff(np.interp(ec, ef, cum)) / np.diff(ec)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    coarse, fine = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
    times = [float(a) for a in sys.argv[3:]] or [16.0, 1e3, 1e5]
    x = coarse["trajectory/x"][:]
    xf = fine["trajectory/x"][:]
    n = len(x)
    if len(xf) < n or abs(edges(x)[0] - edges(xf)[0]) > 1e-9 or abs(edges(x)[-1] - edges(xf)[-1]) > 1e-9:
        sys.exit(f"{sys.argv[2]}: not a finer grid over the same interval")
    dx = x[1] - x[0]
    # the deposit volume: the first output's liquid above the film
    h0, _ = profile(coarse, coarse["trajectory/t"][0])
    volume = np.sum(h0 - h0.min()) * dx
    for t in times:
        cu, cl = profile(coarse, t)
        fu, fl = profile(fine, t)
        e = (np.abs(cu - remap(fu, xf, x)) + np.abs(cl - remap(fl, xf, x))) * dx / volume
        total = e.sum()
        order = np.argsort(e)[::-1]
        cum = np.cumsum(e[order])
        half = int(np.searchsorted(cum, 0.5 * total)) + 1
        ninety = int(np.searchsorted(cum, 0.9 * total)) + 1
        print(
            f"t = {t:g}: L1/V {total:.2e}; half in {half} cells ({100 * half / n:.1f} %), "
            f"90 % in {ninety}; largest at |x| = {np.unique(np.abs(x[order[:8]]).round(3))}"
        )
        ax = np.abs(x)
        shares = [
            (lo, e[(ax >= lo) & (ax < lo + 0.25)].sum() / total)
            for lo in np.arange(0.0, ax.max() + 0.25, 0.25)
        ]
        print("    share per 0.25 of |x|: " + ", ".join(f"{lo:.2f}–{lo + 0.25:.2f}: {s:.2f}" for lo, s in shares if s >= 0.02))


main()
