"""The liquid's right-hand edge in a run file: the jumps of H_x and of the bed's friction mu
across it, and the free-surface slope just upstream of the levee against mu_s (§4 of the
paper; docs/theory/density-ratio.md §4.2).

    python3 data/scenes/density/edge.py RUN.h5 T [CELLS]

At the stored output nearest T, the edge is the last cell where h_u exceeds the film by 1e-3.
Slopes are least-squares fits over CELLS cells (default 4) on each side, starting two cells away
from the edge: on the liquid side H_x-, h_l,x-, h_u,x- and the bed's friction under a thin
liquid mu- = r H_x- + (1 - r) h_l,x-; on the bare side H_x+ = h_l,x+ = mu+. The theory's
prediction from continuity of the grain flux: mu- = mu+, [H_x] = (r - 1) h_u,x-.
"""
import sys
import tomllib

import h5py
import numpy as np

path, t_want = sys.argv[1], float(sys.argv[2])
k = int(sys.argv[3]) if len(sys.argv) > 3 else 4
with h5py.File(path, "r") as f:
    scene = tomllib.loads(f.attrs["scene"] if isinstance(f.attrs["scene"], str) else f.attrs["scene"].decode())
    tr = f["trajectory"]
    t = tr["t"][()]
    i = int(np.argmin(abs(np.log(np.maximum(t, 1e-300)) - np.log(t_want))))
    x, hu, hl = tr["x"][()], tr["h_u"][i], tr["h_l"][i]
r = scene.get("physics", {}).get("density_ratio", 1.0)
mu_s = scene.get("physics", {}).get("mu_s", 0.25)
film = scene.get("regularisation", {}).get("film", 1e-5)
liquid = np.nonzero((hu - film > 1e-3) & (x > 0))[0]
e = liquid[-1]
fit = lambda idx, v: np.polyfit(x[idx], v[idx], 1)[0]
up = np.arange(e - 1 - k, e - 1)
down = np.arange(e + 2, e + 2 + k)
H = hu + hl
Hx_m, hlx_m, hux_m = fit(up, H), fit(up, hl), fit(up, hu)
Hx_p = fit(down, H)
mu_m = r * Hx_m + (1 - r) * hlx_m
print(f"{path}: r = {r}, mu_s = {mu_s}, t = {t[i]:.4g}, edge at x = {x[e]:.4f} (cell {e})")
print(f"  liquid side: H_x- = {Hx_m:+.4f}, h_l,x- = {hlx_m:+.4f}, h_u,x- = {hux_m:+.4f}, mu- = {mu_m:+.4f}")
print(f"  bare side:   H_x+ = mu+ = {Hx_p:+.4f}")
print(f"  jumps: [H_x] = {Hx_p - Hx_m:+.4f} (theory (r - 1) h_u,x- = {(r - 1) * hux_m:+.4f}), [mu] = {Hx_p - mu_m:+.4f}")
print(f"  upstream slope |H_x-| = {abs(Hx_m):.4f} against mu_s = {mu_s}: {'steeper' if abs(Hx_m) > mu_s else 'shallower'}")
