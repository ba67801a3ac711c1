"""Markdown table of a sweep's richardson.csv: per (shape, mu_s) the grids' values, the
estimate +- error bar for alpha = 1 and 10, and the alpha gap (error bars added)."""
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
pts = {}
for r in rows:
    pts[(r["shape"], float(r["mu_s"]), float(r["alpha"]))] = r
print("| shape | μ_s | α = 1: grids | α = 1: estimate | α = 10: grids | α = 10: estimate | gap α1 − α10 |")
print("|---|---|---|---|---|---|---|")
for shape in ("triangle", "quartic"):
    for mu in sorted({k[1] for k in pts if k[0] == shape}):
        cells = []
        e = {}
        for a in (1.0, 10.0):
            r = pts.get((shape, mu, a))
            if r is None:
                cells += ["–", "–"]; continue
            vals = " / ".join(f"{float(v):.4f}" for v in r["trapped_fraction"].split())
            o = r["order"]; o = f"p = {float(o):.2f}" if o[0].isdigit() else "p = 1 assumed"
            cells += [vals, f"{float(r['richardson_estimate']):.4f} ± {float(r['error_bar']):.4f} ({o})"]
            e[a] = (float(r["richardson_estimate"]), float(r["error_bar"]))
        gap = f"{e[1.0][0]-e[10.0][0]:+.4f} ± {e[1.0][1]+e[10.0][1]:.4f}" if len(e) == 2 else "–"
        print(f"| {shape} | {mu:g} | " + " | ".join(cells) + f" | {gap} |")
