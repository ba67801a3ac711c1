#!/bin/sh
# The trapped fraction at t = 1e5 against the density ratio r, triangle and quartic,
# mu_s = 0.25, on the default (moving) mesh at three nested grids; then the table.
#   sh data/scenes/density/trapped.sh [OUT_DIR] [LEVEE] [--set KEY=VALUE ...]
# (the --set arguments go to every run, e.g. --set regularisation.limiter_theta=1)
set -e
here=$(dirname "$0")
out=${1:-density-runs}
levee=${2:-levee}
[ $# -ge 2 ] && shift 2 || shift $#
mkdir -p "$out"
# finest grid first: the runs that matter most come first when time is short
for dx in 0.01 0.02 0.04; do
  for shape in triangle quartic; do
    for r in 0.25 0.5 1 2 4; do
      f="$out/$shape-r$r-dx$dx.h5"
      [ -f "$f" ] && continue
      nice -n 10 "$levee" run "$here/trapped-$shape.toml" --quiet \
        --set physics.density_ratio=$r --set domain.dx=$dx "$@" -o "$f" > "$f.txt" 2>&1 || true
    done
  done
done
python3 "$here/trapped_table.py" "$out"
