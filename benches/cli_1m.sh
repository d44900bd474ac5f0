#!/usr/bin/env bash
# Issue 5: `magfix correct` on a 1M-row rotation file against the csv
# read+write floor (and, if a venv is given, the NumPy/scikit-learn script).
#
#   CARGO_TARGET_DIR=/work/targets/perf benches/cli_1m.sh
#   PYTHON=/tmp/perf-venv/bin/python benches/cli_1m.sh     # also time benches/numpy_pipeline.py
#
# Writes into $WORK (default /tmp/magfix-cli1m): in.csv (100 groups x 72
# stations x 140 samples = 1 008 000 rows), outputs, hyperfine.md, rss.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
T=${CARGO_TARGET_DIR:-target}
W=${WORK:-/tmp/magfix-cli1m}
RUNS=${RUNS:-5}
mkdir -p "$W"
cargo build --release -p magfix-cli --bin magfix --example csv_floor
BIN=$T/release/magfix
FLOOR=$T/release/examples/csv_floor
REF="--field-nt 50000 --dip-deg 65"

# 100 magnetic azimuths, 3.6 deg apart, one group each.
AZ=$(awk 'BEGIN { for (i = 0; i < 100; i++) printf "%s%.1f", (i ? "," : ""), 1 + 3.6 * i }')
if [ ! -s "$W/in.csv" ]; then
  "$BIN" simulate rotation --azimuths-deg "$AZ" --samples-per-station 140 --seed 5 $REF -o "$W/in.csv"
fi
echo "input: $(wc -l < "$W/in.csv") lines, $(stat -c %s "$W/in.csv") bytes"

# Timings (hyperfine when installed: apt-get install -y hyperfine). Each
# command's output is removed before each of its runs: replacing an existing
# 190 MB output makes the kernel free the old file (~0.1 s in rename(2) or
# truncate(2), for magfix and the floor alike), which is not the program's
# work. The second table times the same two commands overwriting.
CMDS=(
  "$BIN correct $W/in.csv -o $W/out_t1.csv $REF --threads 1"
  "$BIN correct $W/in.csv -o $W/out_t2.csv $REF --threads 2"
  "$BIN correct $W/in.csv -o $W/paper_t2.csv $REF --method paper --threads 2"
  "$BIN correct $W/in.csv -o $W/none_t2.csv $REF --method none --threads 2"
  "$FLOOR $W/in.csv $W/floor.csv"
)
PREP=()
for out in out_t1 out_t2 paper_t2 none_t2 floor; do PREP+=(--prepare "rm -f $W/$out.csv"); done
if command -v hyperfine > /dev/null; then
  hyperfine -N --warmup 1 --runs "$RUNS" "${PREP[@]}" --export-markdown "$W/hyperfine.md" "${CMDS[@]}"
  hyperfine -N --warmup 1 --runs "$RUNS" --export-markdown "$W/hyperfine_overwrite.md" \
    "$BIN correct $W/in.csv -o $W/over_t2.csv $REF --threads 2" "$FLOOR $W/in.csv $W/over_floor.csv"
else
  for c in "${CMDS[@]}"; do /usr/bin/time -f "%e s wall  %U s user  %M KB peak RSS  $c" $c; done
fi

# Output independent of the thread count.
cmp "$W/out_t1.csv" "$W/out_t2.csv" && echo "outputs --threads 1 and 2: byte-identical"
echo "output sizes: magfix $(stat -c %s "$W/out_t2.csv"), floor $(stat -c %s "$W/floor.csv") bytes"

# Peak memory (target: <= 3 x the input size).
: > "$W/rss.txt"
for c in "${CMDS[@]}"; do
  /usr/bin/time -f "%M KB peak RSS, %e s wall, %U s user: $c" $c 2>> "$W/rss.txt" > /dev/null
done
cat "$W/rss.txt"

if [ -n "${PYTHON:-}" ]; then
  /usr/bin/time -f "%M KB peak RSS, %e s wall: numpy_pipeline.py" \
    "$PYTHON" benches/numpy_pipeline.py "$W/in.csv" "$W/numpy.csv" $REF
fi
