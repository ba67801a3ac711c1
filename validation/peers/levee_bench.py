"""Run the levee binary on the same scene and tolerances as the peers and emit the same row.

    python3 levee_bench.py --levee /path/to/levee --dx 0.02 --t-end 1e5 --checkpoints 1000 \
        --ref ref_dx0.02.h5 --csv results.csv

Each checkpoint time is a separate `levee run` to that t_end (levee has no wall clock per
output time); `wall_s` is levee's own solver time (`solver/wall_seconds`, output excluded),
`cpu_s` is the CPU time of the whole levee process (user + system, from getrusage), the
more robust number on a shared machine.
"""

from __future__ import annotations

import os
import resource
import subprocess
import tempfile
import time

import levee_rhs as lr
import peer_common as pc


def main() -> None:
    ap = pc.parser(__doc__.split("\n\n")[0])
    ap.add_argument("--levee", default=os.environ.get("LEVEE", "levee"))
    ap.add_argument("--keep", default=None, help="directory to keep the levee files in")
    args = ap.parse_args()
    p, refs = pc.setup(args)
    y0 = lr.initial_state(p)
    rows = []
    outdir = args.keep or tempfile.mkdtemp(prefix="levee_bench_")
    os.makedirs(outdir, exist_ok=True)
    for t_end in pc.checkpoints(args):
        out = os.path.join(outdir, f"levee_dx{p.grid_dx:g}_t{t_end:g}_rtol{args.rtol:g}.h5")
        cmd = [
            args.levee, "run", "-q", "--force", "-o", out,
            "--set", f"domain.dx={args.dx}",
            # the peers' system: the whole domain on the uniform grid
            "--set", "domain.mirror=false",
            "--set", 'domain.mesh="uniform"',
            "--set", f"t_end={t_end}",
            "--set", f"solver.rtol={args.rtol}",
            "--set", f"solver.atol={args.atol}",
            "--set", f"output.times=[{t_end}]",
            "--set", "output.per_decade=0",
            "--set", "output.trajectory=false",
        ]
        print("$", " ".join(cmd), flush=True)
        t0 = time.perf_counter()
        c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL)
        proc = time.perf_counter() - t0
        c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
        pf, _, _, ft, fy, s = lr.read_levee_file(out)
        assert pf == p, (pf, p)
        print(f"  process wall {proc:.2f} s (CPU {cpu:.2f} s), solver {s['wall_seconds']:.2f} s, status {s['status']}")
        rows.append(
            pc.row(
                args, p, refs, y0,
                solver="levee (BDF, exact Jacobian)",
                linear_solver="banded LU (levee default)",
                t_target=t_end, t_reached=ft, y=fy,
                wall=s["wall_seconds"], cpu=cpu, steps=s["steps"],
                rhs_total=s["rhs_evaluations"], rhs_solver=s["rhs_evaluations"],
                jac=s["jacobian_evaluations"], lu=s["lu_factorisations"],
            )
        )
    pc.emit(args, rows)


if __name__ == "__main__":
    main()
