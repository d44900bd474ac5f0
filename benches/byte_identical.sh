#!/usr/bin/env bash
# Byte-identical check of the binary's outputs: runs every command and method on
# every fixture and writes a manifest (one "sha256  name" line per output file,
# stdout, stderr and exit status included).
#
#   benches/byte_identical.sh record /tmp/before.sha256   # on the code before a change
#   ... change the code ...
#   benches/byte_identical.sh verify /tmp/before.sha256   # exits 1 and lists what differs
#
# The manifest is kept outside the repository on purpose: other changes may
# legitimately change outputs, so a restructuring is compared against the
# commit it starts from, not against a committed snapshot. Record on the
# commit you start from (after merging main), verify after each commit.
#
# KEEP=1 keeps the outputs (their folder is printed). MAGFIX=path/to/magfix skips the build (default: `cargo build -p magfix-cli`,
# then target/debug/magfix or $CARGO_TARGET_DIR/debug/magfix).
# The exit status says only whether the outputs were recorded (record) or are
# byte-identical (verify). The import-cycle check of crates/cli/src
# (benches/import_cycles.py) is printed for information only; .ci/run checks
# the folders that have no cycle.
set -euo pipefail

mode=${1:-}
manifest=${2:-}
if [[ ( $mode != record && $mode != verify ) || -z $manifest ]]; then
    echo "usage: $0 record|verify MANIFEST" >&2
    exit 2
fi
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
manifest=$(realpath -m "$manifest")

if [[ -z ${MAGFIX:-} ]]; then
    cargo build -q -p magfix-cli --locked
    MAGFIX=${CARGO_TARGET_DIR:-$root/target}/debug/magfix
fi
M=$(realpath "$MAGFIX")

out=$(mktemp -d)
if [[ -n ${KEEP:-} ]]; then
    echo "outputs kept in $out" >&2
else
    trap 'rm -rf "$out"' EXIT
fi

# run NAME ARGS...: runs magfix in $out/NAME/ and keeps stdout, stderr and status.
run() {
    local name=$1
    shift
    mkdir -p "$out/$name"
    (cd "$out/$name" && { "$M" "$@" >stdout 2>stderr; echo $? >status; } || true)
}

rot=$root/fixtures/rotation.csv
well=$root/fixtures/well.csv
ref=(--field-nt 50000 --dip-deg 65)
geo=(--lat 60.5 --lon 2.1 --date 2020-06-01)
methods=(auto paper msa short-collar none)

for fx in rotation well; do
    f=$root/fixtures/$fx.csv
    for m in "${methods[@]}"; do
        run "correct-$fx-$m" correct "$f" -o out.csv --summary summary.json --method "$m" "${ref[@]}"
        run "correct-$fx-$m-noref" correct "$f" --method "$m"
        run "qc-$fx-$m" qc "$f" --method "$m" "${ref[@]}"
        run "qcjson-$fx-$m" qc "$f" --method "$m" "${ref[@]}" --format json
        run "report-$fx-$m" report "$f" -o report.html --method "$m" "${ref[@]}" \
            --truth "$root/fixtures/${fx}_truth.csv"
    done
    run "correct-$fx-geo" correct "$f" -o out.csv --summary summary.json "${geo[@]}" --grid-convergence-deg 1.5
    run "correct-$fx-drop" correct "$f" -o out.csv --drop-noise "${ref[@]}" --threads 2
    run "correct-$fx-t1" correct "$f" -o out.csv --summary summary.json "${ref[@]}" --threads 1 --batch-bytes 4096
    run "report-$fx-noref" report "$f" -o report.html
    run "report-$fx-geo" report "$f" -o report.html "${geo[@]}" --x-axis row --max-points 100
    run "report-$fx-nocompare" report "$f" -o report.html "${ref[@]}" --no-compare --figure-groups 1
done
run usage-error correct "$rot" --fail-on-qc "${ref[@]}"
run qc-fail-qc qc "$rot" --fail-on-qc "${ref[@]}"
run bad-input correct "$root/fixtures/rotation_params.json"
for model in igrf14 wmm2025; do
    for fmt in text json; do
        run "reference-$model-$fmt" reference --lat 60.5 --lon 2.1 --date 2025-06-01 \
            --altitude-m 100 --model "$model" --format "$fmt"
    done
done
run reference-south reference --lat -45 --lon -170 --date 1990-01-01
run simulate-rotation simulate rotation --seed 7 --inc-deg 20 --azimuths-deg 60,150,240,330 \
    --hard-iron-nt 420,-310,1150 --soft-iron-scale 1.03,1.015 --soft-iron-cross 0.006 \
    --noise-nt 20 --spike-fraction 0.02 --bursts 2 --burst-len 8 \
    -o r.csv --truth r_truth.csv --params r_params.json
run simulate-well simulate well --seed 11 --disturbed-start 40 --disturbed-stations 3 \
    --disturbed-ned-nt 600,0,900 -o w.csv --truth w_truth.csv --params w_params.json
run simulate-well-stdout simulate well --seed 3 --g-unit mps2 --hard-iron-random

# A simulated survey in other units and axes, read back.
run sim-units simulate rotation --seed 5 --g-unit mps2 -o s.csv
run correct-units correct "$out/sim-units/s.csv" --g-unit mps2 --axes x,y,z "${ref[@]}" --summary summary.json

# A BHA change inside one group (two runs' readings without their group
# column): the warning naming --split-runs, and the split runs.
run sim-bha simulate well --seed 5 --runs 2 --hard-iron-random --stations 200 -o w.csv
cut -d, -f1 --complement "$out/sim-bha/w.csv" >"$out/sim-bha/one.csv"
run correct-bha correct ../sim-bha/one.csv -o out.csv --summary summary.json "${ref[@]}"
run correct-bha-split correct ../sim-bha/one.csv -o out.csv --summary summary.json "${ref[@]}" --split-runs
run report-bha-split report ../sim-bha/one.csv -o report.html "${ref[@]}" --split-runs

# magfix survey: stations, WITSML, a correct output with its summary, and
# refusals (an input written into the run's folder, so messages name it
# relatively: in.csv).
# survey_case NAME TEXT ARGS...: `magfix survey in.csv ARGS` with in.csv = TEXT (printf).
survey_case() {
    local name=$1 text=$2
    shift 2
    mkdir -p "$out/$name"
    printf "$text" >"$out/$name/in.csv"
    run "$name" survey in.csv "$@"
}
volve=$root/fixtures/volve
sref=(--field-nt 50000 --dip-deg 72 --declination-deg 4)
run survey-csv survey "$volve/F-4_stations.csv" -o out.csv --summary s.json
run survey-csv-model survey "$volve/F-4_stations.csv" -o out.csv --summary s.json "${sref[@]}" \
    --vs-azimuth-deg 30 --tie-on 0,0,1,2 --md-unit ft --sigma 3 --azi-ref magnetic
run survey-csv-ax survey "$volve/F-4_stations.csv" "${sref[@]}" --tool-code MWD+IFR1+AX
run survey-witsml survey "$volve/NO_15-9-F-4_trajectory.xml" -o out.csv --summary s.json \
    --lat 58.4 --lon 1.9 --date 2010-05-01 --tool-code MWD+SRGM
run survey-witsml-plain survey "$volve/NO_15-9-F-4_trajectory.xml"
run survey-correct-msa survey "../correct-well-msa/out.csv" -o out.csv --summary s.json \
    --correct-summary "../correct-well-msa/summary.json" "${ref[@]}" --declination-deg 2
run survey-correct-nosummary survey "../correct-well-msa/out.csv" "${ref[@]}" --declination-deg 2
run survey-correct-auto survey "../correct-well-auto/out.csv" "${ref[@]}" --declination-deg 2 \
    --correct-summary "../correct-well-auto/summary.json"
survey_case survey-bad-inc 'md,inc,azi\n0,0,0\n100,190,0\n'
survey_case survey-bad-md 'md,inc,azi\n0,0,0\n100,10,0\n90,10,0\n'
survey_case survey-bad-dup 'md,inc,azi\n0,0,0\n0,10,0\n'
survey_case survey-bad-cell 'md,inc,azi\n0,0,0\n100,nan,0\n'
survey_case survey-bad-missing 'depth,inc,azi\n0,0,0\n'
survey_case survey-bad-ragged 'md,inc,azi\n0,0\n'
survey_case survey-bad-empty ''
survey_case survey-bad-header 'md,inc,azi\n'
survey_case survey-bad-utf8 'md,inc,azi\n0,0,0\n5,1,\xff\n'
survey_case survey-bad-group 'well,md,inc,azi\nA,0,0,0\nB,5,1,2\nA,3,1,1\nB,4,1,1\n' --group-by well
survey_case survey-bad-tool 'md,inc,azi\n0,0,0\n100,10,0\n' --tool-code MWD+SRGM
survey_case survey-bad-decl 'md,inc,azi\n0,0,0\n100,10,0\n' --azi-ref magnetic
survey_case survey-bad-code 'md,inc,azi\n0,0,0\n100,10,0\n' "${sref[@]}" --tool-code MWD
survey_case survey-bad-model 'md,inc,azi\n0,0,0\n100,10,0\n' "${sref[@]}" --tool-code X \
    --error-model "$volve/F-4_stations.csv"
survey_case survey-bad-xml '<trajectorys><trajectory uid="t"><trajectoryStation uid="s"><md uom="m">1</md><incl uom="deg">1</incl><azi uom="rad">0</azi></trajectoryStation></trajectory></trajectorys>\n'
survey_case survey-bad-xml-md '<trajectorys><trajectory uid="t">\n<trajectoryStation uid="a"><md uom="m">10</md><incl uom="rad">0</incl><azi uom="rad">0</azi></trajectoryStation>\n<trajectoryStation uid="b"><md uom="m">5</md><incl uom="rad">0</incl><azi uom="rad">0</azi></trajectoryStation>\n</trajectory></trajectorys>\n'
run survey-bad-summary survey ../correct-well-msa/out.csv "${ref[@]}" --declination-deg 2 \
    --correct-summary ../correct-well-msa/out.csv
run survey-bad-summary-group survey ../correct-well-msa/out.csv "${ref[@]}" --declination-deg 2 \
    --correct-summary ../correct-rotation-msa/summary.json

new=$out.manifest
(cd "$out" && find . -type f | LC_ALL=C sort | xargs sha256sum) >"$new"

# For information: import cycles between the files of crates/cli/src.
if command -v python3 >/dev/null 2>&1 && ! python3 benches/import_cycles.py crates/cli/src >&2; then
    echo "note: import cycles above (information only, not part of the exit status)" >&2
fi

status=0

case $mode in
record)
    cp "$new" "$manifest"
    echo "recorded $(wc -l <"$manifest") outputs in $manifest"
    ;;
verify)
    if diff <(cat "$manifest") "$new" >&2; then
        echo "outputs byte-identical ($(wc -l <"$manifest") files)"
    else
        echo "outputs differ from $manifest (above: < recorded, > now)" >&2
        status=1
    fi
    ;;
esac
rm -f "$new"
exit $status
