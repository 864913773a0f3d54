#!/usr/bin/env bash
# The virtual lab's mirror rig calibrated at every ray-space size in a range, with several seeds:
# one line per run with the verdict and the symmetry step's asymmetry (docs/CALIBRATION.md,
# "The smallest ray space").
#   tools/calibration_sizes.sh [FIRST LAST SEEDS]      (default: 28 40 5)
set -euo pipefail
cd "$(dirname "$0")/.."
cli=build/dev/app/symphoto-cli
[[ -x $cli ]] || { echo "calibration_sizes: build first (./symphoto test or cmake --build build/dev)" >&2; exit 1; }
first=${1:-28} last=${2:-40} seeds=${3:-5}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "commit $(git rev-parse --short HEAD)$(git diff --quiet || echo ' (dirty)')"
for ((n = first; n <= last; ++n)); do
  for ((seed = 1; seed <= seeds; ++seed)); do
    if out=$("$cli" calibrate --size "${n}x${n}" --seed "$seed" --out "$tmp/c.json" 2>&1); then verdict=pass; else verdict=FAIL; fi
    symmetry=$(grep -o 'asymmetry residual [0-9.]*%' <<<"$out" | head -n 1 || true)
    echo "${n}x${n} seed $seed: $verdict${symmetry:+ ($symmetry)}"
  done
done
