"""levee's semi-discretisation advanced by SUNDIALS CVODE (through scikit-sundae).

CVODE's BDF (variable order 1-5, Newton iteration) with the banded direct linear solver
(scikit-sundae `linsolver="band"`, SUNDIALS' SUNLinSol_Band / SUNBandMatrix) with
lband = uband = 5, the half-bandwidths of levee's Jacobian in the interleaved ordering, and
no user Jacobian: CVODE's own banded difference-quotient Jacobian (cvLsBandDQJac,
ml + mu + 1 = 11 RHS calls per Jacobian). The RHS is the NumPy one of levee_rhs.py.

CVODE is driven one internal step at a time (CV_ONE_STEP) with the stop time set to the next
checkpoint, so the state is exact there, the step count is known and a wall-time cap can stop
it. scikit-sundae reports only RHS and Jacobian counts; the number of linear-solver setups
(LU factorisations of I - gamma J) is not exposed, so that column stays blank.

Example (figure-2 scene, dx = 0.02, levee's default tolerances, to t = 1e5 via t = 1000):

    python3 cvode.py --dx 0.02 --t-end 1e5 --checkpoints 1000 --cap 1200 \
        --ref ref_dx0.02.h5 --csv results.csv
"""

from __future__ import annotations

import numpy as np
from sksundae.cvode import CVODE

import levee_rhs as lr
import peer_common as pc


def main() -> None:
    args = pc.parser(__doc__.split("\n\n")[0]).parse_args()
    p, refs = pc.setup(args)
    y0 = lr.initial_state(p)
    f = pc.CountingRhs(p)

    def rhsfn(t, y, yp):
        f(y, yp)

    cps = pc.checkpoints(args)
    bw = lr.HALF_BANDWIDTH
    rows = []
    clock = pc.Clock()
    solver = CVODE(
        rhsfn,
        method="BDF",
        rtol=args.rtol,
        atol=args.atol,
        linsolver="band",
        lband=bw,
        uband=bw,
        max_num_steps=100_000_000,
    )
    solver.init_step(0.0, y0)
    steps = 0
    nfev = njev = 0
    t = 0.0
    y = y0.copy()
    message = ""
    k = 0

    def record(t_target, t_reached, y):
        rows.append(
            pc.row(
                args, p, refs, y0,
                solver="CVODE (scikit-sundae)",
                linear_solver=f"band (SUNLinSol_Band, lband=uband={bw}), DQ Jacobian",
                t_target=t_target, t_reached=t_reached, y=y,
                wall=clock.wall(), cpu=clock.cpu(), steps=steps, rhs_total=f.calls,
                rhs_solver=nfev, jac=njev, lu="",
            )
        )

    while k < len(cps):
        res = solver.step(cps[k], method="onestep", tstop=cps[k])
        if not res.success:
            message = res.message
            break
        steps += 1
        t, y, nfev, njev = float(res.t), res.y, res.nfev, res.njev
        clock.progress(t, steps, f"{njev} Jacobians")
        if t >= cps[k] * (1.0 - 1e-14):
            record(cps[k], t, y)
            k += 1
        elif clock.wall() > args.cap:
            message = f"wall-time cap {args.cap:g} s reached"
            break
    for t_target in cps[k:]:
        record(t_target, t, np.asarray(y))
    print(f"CVODE: {message or 'completed'}")
    pc.emit(args, rows)


if __name__ == "__main__":
    main()
