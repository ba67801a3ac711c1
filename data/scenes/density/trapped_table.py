"""The table of the density-ratio study from the run files of trapped.sh.

    python3 data/scenes/density/trapped_table.py OUT_DIR [--plot PNG]

Per shape and r: the trapped fraction at t = 1e5 on each grid, steps, whether the run entered
the ill-posed region (largest illposed_length over the outputs), and, where the run is well
posed and the three grids converge monotonically, the Richardson estimate with the error bar
|f_fine - estimate| (order from the three grids). Where it is ill posed, no error bar: the
grid dependence is shown instead. With --plot, also the figure of the trapped fraction against
r: the Richardson estimate with its error bar where well posed, and where ill posed each grid's
fraction (no error bar: the answer depends on the grid).
"""
import glob
import math
import os
import re
import sys

import h5py

args = [a for a in sys.argv[1:]]
plot = None
if "--plot" in args:
    k = args.index("--plot")
    plot = args[k + 1]
    del args[k : k + 2]
out = args[0] if args else "density-runs"
rows = {}
for f in sorted(glob.glob(os.path.join(out, "*.h5"))):
    m = re.fullmatch(r"(triangle|quartic)-r([0-9.]+)-dx([0-9.]+)\.h5", os.path.basename(f))
    if not m:
        continue
    shape, r, dx = m.group(1), float(m.group(2)), float(m.group(3))
    with h5py.File(f, "r", locking=False) as h:
        d = h["diagnostics"]
        tf = float(d["trapped_fraction"][-1])
        t = float(d["t"][-1])
        ill = float(d["illposed_length"][()].max()) if "illposed_length" in d else float("nan")
        steps = int(h["solver"].attrs.get("steps", -1)) if "solver" in h else -1
        status = h.attrs.get("status", b"")
        status = status.decode() if isinstance(status, bytes) else str(status)
    if not status.startswith("complete"):
        continue  # a run still going (or failed) is not in the table
    rows.setdefault((shape, r), []).append((dx, tf, t, ill, steps, status))

print("| shape | r | dx | trapped fraction | steps | max illposed_length | status |")
print("| --- | --- | --- | --- | --- | --- | --- |")
for (shape, r), runs in sorted(rows.items()):
    for dx, tf, t, ill, steps, status in sorted(runs, reverse=True):
        print(f"| {shape} | {r:g} | {dx:g} | {tf:.4f} | {steps} | {ill:.3g} | {status.split(':')[0]} (t = {t:g}) |")
print()
well, ill_points = [], []  # (shape, r, estimate, bar) and (shape, r, dx, fraction)
print("| shape | r | finest | Richardson estimate | error bar | order | grid dependence (coarse, middle, fine) |")
print("| --- | --- | --- | --- | --- | --- | --- |")
for (shape, r), runs in sorted(rows.items()):
    runs = sorted(runs, reverse=True)
    fs = [x[1] for x in runs]
    ill = max(x[3] for x in runs)
    spread = ", ".join(f"{v:.4f}" for v in fs)
    if len(fs) == 3 and not ill > 0:
        d1, d2 = fs[0] - fs[1], fs[1] - fs[2]
        if d2 != 0 and d1 / d2 > 1:
            p = math.log2(d1 / d2)
            est = fs[2] - d2 / (2**p - 1)
            print(f"| {shape} | {r:g} | {fs[2]:.4f} | {est:.4f} | {abs(fs[2] - est):.4f} | {p:.2f} | {spread} |")
            well.append((shape, r, est, abs(fs[2] - est)))
            continue
        print(f"| {shape} | {r:g} | {fs[-1]:.4f} | not monotone | - | - | {spread} |")
    elif ill > 0:
        print(f"| {shape} | {r:g} | {fs[-1]:.4f} | ill posed: none | - | - | {spread} |")
        ill_points.extend((shape, r, x[0], x[1]) for x in runs)
    else:
        print(f"| {shape} | {r:g} | {fs[-1]:.4f} | {len(fs)} grid(s) only | - | - | {spread} |")

if plot:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    colours = {"triangle": "tab:red", "quartic": "tab:blue"}
    markers = {0.04: "v", 0.02: "s", 0.01: "^"}
    for shape, c in colours.items():
        pts = sorted((r, e, b) for s_, r, e, b in well if s_ == shape)
        if pts:
            ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts],
                        color=c, marker="o", capsize=4, label=f"{shape}: Richardson ± error bar")
        for s_, r, dx, f in ill_points:
            if s_ == shape:
                ax.scatter([r], [f], color=c, marker=markers.get(dx, "x"), facecolors="none")
    for dx, m in markers.items():
        ax.scatter([], [], color="k", marker=m, facecolors="none", label=f"ill posed, Δx = {dx}")
    ax.axvspan(1, 4.4, color="0.9", zorder=0)
    ax.text(1.05, 0.5, "r > 1: ill posed where\nthe bed yields", fontsize=9)
    ax.set_xscale("log", base=2)
    ax.set_xticks([0.25, 0.5, 1, 2, 4], ["0.25", "0.5", "1", "2", "4"])
    ax.set_xlabel("density ratio r = Δρ_liquid / Δρ_bed")
    ax.set_ylabel("trapped fraction at t = 1e5")
    ax.set_ylim(-0.03, 1.05)
    ax.set_title("μ_s = 0.25, α = 1, moving mesh Δx = 0.04 / 0.02 / 0.01")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(plot, dpi=120)
    print(f"wrote {plot}")
