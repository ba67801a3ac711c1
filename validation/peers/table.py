"""Markdown table of a results CSV, with wall/CPU ratios to the levee row of the same grid,
tolerance and end time.

    python3 table.py results.csv
"""

from __future__ import annotations

import csv
import sys


def main() -> None:
    rows = list(csv.DictReader(open(sys.argv[1])))
    key = lambda r: (r["dx"], r["rtol"], r["atol"], r["t_target"])  # noqa: E731
    levee = {key(r): r for r in rows if r["solver"].startswith("levee")}
    print(
        "| solver | dx (N) | rtol/atol | t | finished | wall s | CPU s | steps | RHS (all / "
        "outside Jac) | Jac | LU | rel L1 err state | rel L1 err h_u | wall ratio | CPU ratio |"
    )
    print("|" + "---|" * 15)
    rows.sort(key=lambda r: (float(r["dx"]), float(r["t_target"]), r["solver"]))
    for r in rows:
        lv = levee.get(key(r))
        fin = "yes" if r["finished"] == "1" else f"no, reached t = {r['t_reached']}"
        if lv and r["finished"] == "1":
            rw = f"{float(r['wall_s']) / float(lv['wall_s']):.1f}"
            rc = f"{float(r['cpu_s']) / float(lv['cpu_s']):.1f}"
        elif lv:
            rw = f"> {float(r['wall_s']) / float(lv['wall_s']):.0f}"
            rc = f"> {float(r['cpu_s']) / float(lv['cpu_s']):.0f}"
        else:
            rw = rc = ""
        print(
            f"| {r['solver']} | {r['dx']} ({r['cells']}) | {r['rtol']}/{r['atol']} | "
            f"{r['t_target']} | {fin} | {r['wall_s']} | {r['cpu_s']} | {r['steps']} | "
            f"{r['rhs_evals_total']} / {r['rhs_evals_solver']} | {r['jac_evals']} | "
            f"{r['lu_or_setups'] or 'n/a'} | {r['err_rel_l1_state'] or '-'} | "
            f"{r['err_rel_l1_h_u'] or '-'} | {rw} | {rc} |"
        )


if __name__ == "__main__":
    main()
