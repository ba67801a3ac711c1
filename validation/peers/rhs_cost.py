"""CPU cost of one NumPy RHS call (to separate the Python RHS from the solvers' own work).

    python3 rhs_cost.py --dx 0.02 0.04
"""

from __future__ import annotations

import argparse
import time

import levee_rhs as lr


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--dx", type=float, nargs="+", default=[0.02, 0.04])
    ap.add_argument("--calls", type=int, default=2000)
    args = ap.parse_args()
    for dx in args.dx:
        p = lr.Params(dx=dx)
        y = lr.initial_state(p)
        out = y.copy()
        best = float("inf")
        for _ in range(3):
            c0 = time.process_time()
            for _ in range(args.calls):
                lr.rhs(p, y, out)
            best = min(best, (time.process_time() - c0) / args.calls)
        print(f"dx = {dx:g} (N = {p.cells}): {best * 1e6:.0f} us CPU per NumPy RHS call (best of 3)")


if __name__ == "__main__":
    main()
