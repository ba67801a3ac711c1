"""The alpha gap extrapolated directly: per (shape, mu_s) the gap alpha=1 minus alpha=10 on
each grid of a sweep's richardson.csv (grids with ratio 2), its Richardson limit and GCI."""
import csv, sys, math
rows = {(r["shape"], float(r["mu_s"]), float(r["alpha"])): r for r in csv.DictReader(open(sys.argv[1]))}
print("| shape | μ_s | gap on N = 500 / 1000 / 2000 (points) | order | extrapolated gap |")
print("|---|---|---|---|---|")
for (shape, mu, a), r in sorted(rows.items()):
    if a != 1.0 or (shape, mu, 10.0) not in rows: continue
    f1 = [float(v) for v in r["trapped_fraction"].split()]
    f10 = [float(v) for v in rows[(shape, mu, 10.0)]["trapped_fraction"].split()]
    g = [x - y for x, y in zip(f1, f10)]
    d12, d23 = g[0] - g[1], g[1] - g[2]
    if d12 * d23 > 0 and d12 / d23 > 1:
        p = math.log2(d12 / d23); v = g[2] - d23 / (2**p - 1); e = 1.25 * abs(v - g[2]); ps = f"{p:.2f}"
    else:
        v = g[2] + (g[2] - g[1]); e = 3 * abs(v - g[2]); ps = "1 assumed"
    print(f"| {shape} | {mu:g} | " + " / ".join(f"{100*x:.2f}" for x in g) + f" | {ps} | {100*v:.2f} ± {100*e:.2f} |")
