#!/usr/bin/env bash
# Time of `magfix correct --shared-interference` against the number of
# groups K, on a rotation test with a casing next to the sensor at EVERY
# bearing (1 500 nT along the bearing: no majority agrees, so the exclusion
# search runs to the majority limit and the jackknife follows) and on the
# same bearings without the casing. One run each, --threads 1, wall seconds
# (/usr/bin/time); the outputs of every binary given are compared with the
# first's.
#
#   benches/shared_scaling.sh [MAGFIX ...]    # default: target/release/magfix
#
# K = 8, 16, 32, 64 bearings evenly spread from 0°; 72 toolface stations ×
# 10 samples per group (720 rows). Override with KS="8 16".
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bins=("$@")
if [[ ${#bins[@]} -eq 0 ]]; then
    cargo build -q --release -p magfix-cli --locked
    bins=("${CARGO_TARGET_DIR:-$root/target}/release/magfix")
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
sim=${bins[0]}
printf '%-6s %4s' case K
for i in "${!bins[@]}"; do printf ' %10s' "bin$i s"; done
echo
for K in ${KS:-8 16 32 64}; do
    az=$(awk -v k="$K" 'BEGIN { for (i = 0; i < k; i++) printf "%s%g", (i ? "," : ""), i * 360 / k }')
    "$sim" simulate rotation --azimuths-deg "$az" --earth-field-nt 1500,0,0 \
        --earth-field-frame bearing -o "$out/casing.csv"
    "$sim" simulate rotation --azimuths-deg "$az" -o "$out/clean.csv"
    for f in casing clean; do
        printf '%-6s %4d' "$f" "$K"
        for i in "${!bins[@]}"; do
            t=$( { /usr/bin/time -f '%e' "${bins[$i]}" correct "$out/$f.csv" \
                --field-nt 50000 --dip-deg 65 --shared-interference --threads 1 \
                -o "$out/$f.$i.csv" --summary "$out/$f.$i.json" 2>&1 >/dev/null || true; } | tail -1)
            if [[ $i -gt 0 ]] && ! { cmp -s "$out/$f.0.csv" "$out/$f.$i.csv" &&
                cmp -s "$out/$f.0.json" "$out/$f.$i.json"; }; then
                t="$t(differs)"
            fi
            printf ' %10s' "$t"
        done
        echo
    done
done
