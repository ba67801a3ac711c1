#!/usr/bin/env python3
"""Where a run has deformed the bed, at chosen output times (docs/results.md, "Rigid bed: why the steps grow with N").

For each requested time (the nearest output of `/trajectory/t`), prints the x > 0 extent of
the output-grid cells with |h_l - 1| > THRESHOLD, the deepest dip and highest bulge of h_l
with their positions, and the liquid's extent (h_u above twice the film). The bed starts at
h_l = 1 (the default scene's).

    python3 deformation_extent.py FILE.h5 [t1 t2 ...] [--threshold 1e-4] [--film 1e-5]
"""
import argparse

import h5py
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("file")
ap.add_argument("times", nargs="*", type=float, default=[1.0, 10.0, 100.0, 1e5])
ap.add_argument("--threshold", type=float, default=1e-4)
ap.add_argument("--film", type=float, default=1e-5)
a = ap.parse_args()

f = h5py.File(a.file)
tr = f["trajectory"]
t = tr["t"][:]
x = f["grid/x"][:]
right = x > 0
for want in a.times:
    k = int(np.argmin(abs(t - want)))
    d = tr["h_l"][k][right] - 1.0
    xr = x[right]
    deformed = xr[abs(d) > a.threshold]
    liquid = xr[tr["h_u"][k][right] > 2 * a.film]
    extent = f"{deformed.max():.3f}" if deformed.size else "none"
    print(
        f"t = {t[k]:.3g}: deformed out to x = {extent}; "
        f"dip {-d.min():.4f} at {xr[d.argmin()]:.3f}, bulge {d.max():.4f} at {xr[d.argmax()]:.3f}; "
        f"liquid out to {liquid.max() if liquid.size else float('nan'):.3f}"
    )
