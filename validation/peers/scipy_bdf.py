"""levee's semi-discretisation advanced by scipy's BDF (solve_ivp's method="BDF").

scipy.integrate.BDF is driven step by step (the same solver solve_ivp(method="BDF") builds)
so that a wall-time cap can stop it and the step count is known. Jacobian: scipy's finite
differences with column grouping over `jac_sparsity` (the block-pentadiagonal pattern of
levee_rhs.jac_sparsity, 11 column groups), sparse LU (scipy.sparse.linalg.splu).

Example (the figure-2 scene at dx = 0.02, levee's default tolerances, to t = 1e5, with the
state at t = 1000 reported too):

    python3 scipy_bdf.py --dx 0.02 --t-end 1e5 --checkpoints 1000 --cap 1200 \
        --ref ref_dx0.02.h5 --csv results.csv
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import BDF

import levee_rhs as lr
import peer_common as pc


def main() -> None:
    args = pc.parser(__doc__.split("\n\n")[0]).parse_args()
    p, refs = pc.setup(args)
    y0 = lr.initial_state(p)
    f = pc.CountingRhs(p)
    cps = pc.checkpoints(args)
    rows = []
    clock = pc.Clock()
    solver = BDF(
        lambda t, y: f(y),
        0.0,
        y0,
        args.t_end,
        rtol=args.rtol,
        atol=args.atol,
        jac_sparsity=lr.jac_sparsity(p),
    )
    steps = 0
    k = 0
    message = ""

    def record(t_target, t_reached, y):
        rows.append(
            pc.row(
                args, p, refs, y0,
                solver="scipy BDF",
                linear_solver="splu (SuperLU), FD Jacobian over jac_sparsity",
                t_target=t_target, t_reached=t_reached, y=y,
                wall=clock.wall(), cpu=clock.cpu(), steps=steps, rhs_total=f.calls,
                rhs_solver=solver.nfev, jac=solver.njev, lu=solver.nlu,
            )
        )

    while solver.status == "running":
        message = solver.step()
        if solver.status == "failed":
            break
        steps += 1
        clock.progress(solver.t, steps, f"{solver.njev} Jacobians {solver.nlu} LU")
        while k < len(cps) and solver.t >= cps[k]:
            y = solver.y if cps[k] == solver.t else solver.dense_output()(cps[k])
            record(cps[k], cps[k], np.asarray(y))
            k += 1
        if clock.wall() > args.cap and solver.status == "running":
            message = f"wall-time cap {args.cap:g} s reached"
            break
    for t_target in cps[k:]:
        record(t_target, solver.t, solver.y)
    print(f"scipy BDF: {message or solver.status}")
    pc.emit(args, rows)


if __name__ == "__main__":
    main()
