#!/usr/bin/env bash
# Regenerates docs/results.md's tables and the plots under docs/results/ from this tree's build.
#
#   docs/results/generate.sh [GATEWAY]     (default build/gateway/reckon-gateway)
#
# The page names the commit it was generated from: HEAD (marked if the sources the gateway is built
# from have uncommitted changes), or RESULTS_COMMIT=<hash> when the binary was built from another
# commit than the one checked out (e.g. the regeneration is being committed on top of it).
#
# Run from anywhere inside the repository; every path is relative to its top. The CSV output of
# each analyze run goes to build/results-csv/ (not committed); docs/results/tables.py turns it into
# the tables between the `<!-- generated:NAME -->` markers of docs/results.md and leaves the prose
# alone, so read the prose again after a regeneration: it may no longer match the numbers.
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"
G=${1:-build/gateway/reckon-gateway}
CSV=build/results-csv
PLOTS=docs/results
[ -x "$G" ] || { echo "generate.sh: no gateway binary at $G (build the target reckon-gateway first)" >&2; exit 1; }
mkdir -p "$CSV"
rm -f "$CSV"/*.csv

# Our simulator: eleven courses per seed; both pipelines and all sixteen estimators (analyze's
# defaults with --all-experiments). Conditions:
#   mag         the magnetometer fitted (ellipsoid) on the simulated figure-eight, nothing else
#   dance       + the accelerometer fitted on that same figure-eight
#   all         + the accelerometer (ellipsoid) and gyro bias (still-mean) from the 26 calib-accel poses
#   thesislike  the thesis's own calibrations (magnetometer min/max, six-position, still-mean)
for s in 1 2 3 4 5 6 7 8; do
  "$G" analyze --all-experiments --seed "$s" --format csv > "$CSV/oursim-mag-seed$s.csv"
  "$G" analyze --all-experiments --seed "$s" --format csv --accel-calibration dance > "$CSV/oursim-dance-seed$s.csv"
  "$G" analyze --all-experiments --seed "$s" --format csv \
      --accel-calibration ellipsoid --gyro-calibration still-mean > "$CSV/oursim-all-seed$s.csv"
  "$G" analyze --all-experiments --seed "$s" --format csv --nav thesis \
      --mag-calibration minmax --accel-calibration six-position --gyro-calibration still-mean > "$CSV/oursim-thesislike-seed$s.csv"
done

# The independent simulator (tests/data/indsim, seeds 1-4): each seed's magnetometer fitted on its
# own figure-eight (and, for dance, its accelerometer too).
"$G" analyze --dataset tests/data/indsim --seeds tuning=1,2 --seeds validation=3,4 \
    --algorithms all --nav both --format csv > "$CSV/indsim-mag.csv"
"$G" analyze --dataset tests/data/indsim --seeds tuning=1,2 --seeds validation=3,4 \
    --algorithms all --nav both --format csv --accel-calibration dance > "$CSV/indsim-dance.csv"

# The plots docs/results.md embeds (our simulator: seed 1, a tuning seed; indsim: seed 3, a
# validation seed). analyze names them <course>-<nav>-<algorithm>.svg.
rm -f "$PLOTS"/*.svg
TMP=$(mktemp -d build/results-plots.XXXXXX)
trap 'rm -rf "$TMP"' EXIT
"$G" analyze --all-experiments --seed 1 --experiments square-16,spiral,squares,line-28,square-28 \
    --algorithms tilt,madgwick --plots "$TMP/mag" > /dev/null
"$G" analyze --all-experiments --seed 1 --experiments line-28 --algorithms tilt \
    --accel-calibration dance --plots "$TMP/dance" > /dev/null
"$G" analyze --dataset tests/data/indsim --seeds 3 --experiments line-28,square-28 \
    --algorithms tilt,madgwick --plots "$TMP/indsim" > /dev/null
for f in square-16-strapdown-tilt square-16-strapdown-madgwick square-16-thesis-madgwick square-28-thesis-tilt \
         spiral-strapdown-tilt squares-strapdown-tilt line-28-strapdown-tilt line-28-strapdown-madgwick; do
  cp "$TMP/mag/$f.svg" "$PLOTS/$f.svg"
done
cp "$TMP/dance/line-28-strapdown-tilt.svg" "$PLOTS/line-28-strapdown-tilt-dance.svg"
for f in seed3-line-28-strapdown-tilt seed3-square-28-strapdown-tilt seed3-square-28-strapdown-madgwick; do
  cp "$TMP/indsim/$f.svg" "$PLOTS/indsim-$f.svg"
done

if [ -n "${RESULTS_COMMIT:-}" ]; then
  commit=$(git rev-parse --short "$RESULTS_COMMIT")
else
  commit=$(git rev-parse --short HEAD)
  git diff --quiet HEAD -- common gateway CMakeLists.txt || commit="$commit + uncommitted changes"
fi
python3 docs/results/tables.py "$CSV" docs/results.md "$commit"
echo "generate.sh: docs/results.md and $PLOTS/*.svg regenerated from $G ($commit)"
