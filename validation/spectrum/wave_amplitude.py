#!/usr/bin/env python3
"""Grid-scale wave in the liquid interior of a moving-mesh run (docs/results.md, "Rigid bed: why the steps grow with N").

Reads the last checkpoint's model state (`/checkpoint/*/model_state`: per cell q_u, q_l and
its right node, whole domain [-X, X]) of a levee HDF5 file and prints, over the left half's
interior (0.85 x_f < x < -0.3, x_f the left front), the largest and the rms deviation of the
cell averages h_u and h_l from a local quartic fit over 2 ceil(N/60) + 1 cells, and the
correlation of the two layers' deviations (-1: the free surface h_u + h_l is unchanged).

    python3 wave_amplitude.py FILE.h5 [X]
"""
import sys

import h5py
import numpy as np

f = h5py.File(sys.argv[1])
X = float(sys.argv[2]) if len(sys.argv) > 2 else 10.0
groups = [f["checkpoint/" + k] for k in f["checkpoint"] if k != "x"]
g = max(groups, key=lambda g: g.attrs["t"])
y = g["model_state"][:]
n = len(y) // 3
nodes = np.r_[-X, y[2::3][:-1], X]
width = np.diff(nodes)
xc = 0.5 * (nodes[1:] + nodes[:-1])
dref = 2 * X / n
hu, hl = y[0::3] * dref / width, y[1::3] * dref / width
xf = xc[np.where(hu > 1e-3)[0][0]]
half = max(5, -(-n // 60))
ru, rl = [], []
for c in range(half, n // 2):
    if 0.85 * xf < xc[c] < -0.3:
        s = slice(c - half, c + half + 1)
        for h, r in ((hu, ru), (hl, rl)):
            r.append(h[c] - np.polyval(np.polyfit(xc[s] - xc[c], h[s], 4), 0.0))
ru, rl = np.array(ru), np.array(rl)
print(
    f"t {g.attrs['t']:g}, N {n}: h_u deviation max {np.abs(ru).max():.1e} rms "
    f"{np.sqrt(np.mean(ru**2)):.1e}; h_l max {np.abs(rl).max():.1e}; "
    f"correlation {np.corrcoef(ru, rl)[0, 1]:.3f}"
)
