#!/usr/bin/env bash
# CVODE, scipy BDF and levee on exactly the same semi-discretisation (the figure-2 scene on
# the whole domain, uniform grid), one after the other in one invocation, so that their CPU
# ratios come from one machine state.
#   validation/peers/side_by_side.sh [DX] [T_END] [CSV]      (defaults 0.04, 1e5)
# Needs the Python packages of requirements.txt and a release build of levee
# (LEVEE=path, default ../../target/release/levee).
set -euo pipefail
cd "$(dirname "$0")"
LEVEE=${LEVEE:-../../target/release/levee}
DX=${1:-0.04}
T=${2:-1e5}
CSV=${3:-side_by_side_dx$DX.csv}
WORK=$(mktemp -d)
rm -f "$CSV"
echo "$ reference: levee rtol 1e-10 / atol 1e-12, dx = $DX, states at t = 1000 and $T"
"$LEVEE" run -q --force -o "$WORK/ref.h5" --set domain.dx="$DX" --set domain.mirror=false \
    --set 'domain.mesh="uniform"' --set solver.rtol=1e-10 --set solver.atol=1e-12 \
    --set "output.times=[1000.0,$T]" --set output.per_decade=0
python3 cvode.py --dx "$DX" --t-end "$T" --checkpoints 1000 --cap 1800 --ref "$WORK/ref.h5" --csv "$CSV"
python3 scipy_bdf.py --dx "$DX" --t-end "$T" --checkpoints 1000 --cap 1800 --ref "$WORK/ref.h5" --csv "$CSV"
python3 levee_bench.py --levee "$LEVEE" --dx "$DX" --t-end "$T" --checkpoints 1000 --ref "$WORK/ref.h5" --csv "$CSV"
python3 table.py "$CSV"
rm -rf "$WORK"
