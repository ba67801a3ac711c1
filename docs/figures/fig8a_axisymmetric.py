"""Fig 8a planar and axisymmetric on one plot.

Reads two `levee sweep` summaries and draws the trapped fraction at t = 1e5 against mu_s:

    levee sweep data/scenes/paper/fig8a.toml --set domain.mirror=true -o planar
    levee sweep data/scenes/axisymmetric/fig8a.toml -o axi
    python3 docs/figures/fig8a_axisymmetric.py planar/summary.csv axi/summary.csv \
        docs/figures/fig8a-axisymmetric.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def series(path):
    out = {}
    for row in csv.DictReader(open(path)):
        key = (row["shape"], float(row["alpha"]))
        out.setdefault(key, []).append((float(row["mu_s"]), 100 * float(row["trapped_fraction"])))
    return {k: sorted(v) for k, v in out.items()}


def main(planar, axi, png):
    fig, ax = plt.subplots(figsize=(7.5, 5))
    colours = {"triangle": "tab:red", "quartic": "tab:blue"}
    for path, geometry, style in [(planar, "planar", "-"), (axi, "axisymmetric", "--")]:
        for (shape, alpha), pts in series(path).items():
            name = {"triangle": "triangle" if geometry == "planar" else "cone"}.get(shape, shape)
            ax.plot(
                [p[0] for p in pts],
                [p[1] for p in pts],
                style,
                color=colours.get(shape, "tab:green"),
                marker="x" if alpha == 1 else "o",
                mfc="none",
                label=f"{geometry}: {name}, alpha = {alpha:g}",
            )
    ax.set_xlabel("mu_s")
    ax.set_ylabel("trapped fraction at t = 1e5 (%)")
    ax.set_ylim(0, 105)
    ax.set_title("fig 8a, planar (solid) and axisymmetric (dashed), dx = dr = 0.02")
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    main(*sys.argv[1:4])
