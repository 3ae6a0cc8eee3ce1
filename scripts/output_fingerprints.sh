#!/usr/bin/env bash
# Fingerprints of what every shipped scene writes (front.csv, surface/, fields/, and the
# histories phases.csv, gauges.csv, steps.csv, density_error.csv), for checking
# that a refactoring changes no result: run it before and after, then diff the two files.
#
#   scripts/output_fingerprints.sh OUT.txt [ISPH_BINARY]
#   diff before.txt after.txt && echo identical
#
# Each scene in data/scenes (including multiphase/ and stability/) runs at its own dx and
# numerics but to a short end time T (listed below, chosen so that the whole set takes a few
# minutes on 2 cores), with output times T/2 and T and a history every T/20; the scene is copied
# with those three lines changed, nothing else. summary.json is not fingerprinted: it holds
# wall-clock times.
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(realpath -m "$1")
bin=${2:-target/release/isph}
threads=${THREADS:-2}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# scene : end time T [s]
scenes=(
    "dambreak_mud.toml:0.2"
    "dambreak_water_ko.toml:0.6"
    "dambreak_water_mm.toml:0.2"
    "gate_regular.toml:0.06"
    "gate_submerged.toml:0.06"
    "hydrostatic.toml:1.0"
    "poiseuille_hb.toml:0.03"
    "multiphase/landslide.toml:0.1"
    "multiphase/landslide_small.toml:0.2"
    "multiphase/lock_exchange.toml:0.5"
    "multiphase/two_layer_hydrostatic.toml:0.5"
    "stability/adaptive_largest.toml:0.2"
    "stability/gate_no_tailwater.toml:0.03"
    "stability/hydrostatic_20s.toml:1.0"
    "stability/mud_stiff_regularisation.toml:0.06"
    "stability/power_law_n02.toml:0.1"
    "stability/rigid_column.toml:0.2"
    "stability/shear_thickening_n15.toml:0.1"
    "stability/water_impact_fallback.toml:0.3"
    "stability/water_les_impact.toml:0.3"
)
# every shipped scene must be in the list
shipped=$(cd data/scenes && find . -name '*.toml' | sed 's|^\./||' | sort)
listed=$(printf '%s\n' "${scenes[@]}" | cut -d: -f1 | sort)
if [ "$shipped" != "$listed" ]; then
    echo "scene list out of date:" >&2
    diff <(echo "$listed") <(echo "$shipped") >&2 || true
    exit 1
fi

: >"$out"
for entry in "${scenes[@]}"; do
    scene=${entry%%:*}
    t=${entry##*:}
    half=$(python3 -c "print($t/2)")
    hist=$(python3 -c "print($t/20)")
    copy="$work/$(echo "$scene" | tr / _)"
    sed -e "s|^t_end_s *=.*|t_end_s = $t|" \
        -e "s|^times_s *=.*|times_s = [$half, $t]|" \
        -e "/^\[output\]/,/^\[/ s|^history_interval_s *=.*|history_interval_s = $hist|" \
        "data/scenes/$scene" >"$copy"
    dir="$work/run_$(basename "$copy" .toml)"
    start=$(date +%s.%N)
    "$bin" run "$copy" --out "$dir" --threads "$threads" --quiet >/dev/null
    secs=$(python3 -c "import time; print(f'{time.time() - $start:.1f}')")
    (cd "$dir" && { find front.csv phases.csv gauges.csv steps.csv density_error.csv surface fields -type f 2>/dev/null || true; } | sort | xargs sha256sum) |
        sed "s|^|$scene |" >>"$out"
    echo "$scene: T = $t s, $(grep -c "^$scene " "$out") files, ${secs} s" >&2
done
