#!/usr/bin/env bash
# The validation suite with every wall model side by side (issue 12; docs/fidelity.md): runs
# `slosh validate` once per model (the flags below) into OUT_DIR/<model>/ and prints one Markdown
# table, a row per comparison and a column per model, the RMS error of each (or "stopped" with
# the time for a case whose simulation stopped).
#
#   scripts/validation_models.sh [OUT_DIR]             (default a temporary folder)
#   REFINE=2 SLOSH=target/release/slosh scripts/validation_models.sh out
set -uo pipefail
cd "$(dirname "$0")/.."
slosh=${SLOSH:-target/release/slosh}
refine=${REFINE:-1}
if [ -n "${1:-}" ]; then
    work=$1
    mkdir -p "$work"
else
    work=$(mktemp -d)
    trap 'rm -rf "$work"' EXIT
fi
models=(
    "repulsive|"
    "dummy|--walls dummy"
    "dummy, δ = 0.1|--walls dummy --diffusion 0.1"
    "dummy, smooth wall pressure|--walls dummy --wall-pressure-force smooth"
    "dummy, smooth wall pressure, δ = 0.1|--walls dummy --wall-pressure-force smooth --diffusion 0.1"
    "dummy, Wendland C2|--walls dummy --kernel wendland-c2"
    "dummy, Wendland C2, δ = 0.1|--walls dummy --kernel wendland-c2 --diffusion 0.1"
    "dummy, Wendland C2 at h = 1.6 dp|--walls dummy --kernel wendland-c2 --smoothing-ratio 1.6"
    "dummy, Wendland C2 at h = 1.6 dp, δ = 0.1|--walls dummy --kernel wendland-c2 --smoothing-ratio 1.6 --diffusion 0.1"
)
columns=()
for entry in "${models[@]}"; do
    name=${entry%%|*}
    flags=${entry#*|}
    folder="$work/model$(( ${#columns[@]} + 1 ))"
    columns+=("$name|$folder")
    echo "validating: $name (slosh validate --refine $refine $flags)" >&2
    # A case that stops is a row of the report, not the end of the table.
    # shellcheck disable=SC2086
    "$slosh" validate --refine "$refine" $flags --out "$folder" >&2 || true
done
python3 - "${columns[@]}" <<'PY'
import csv, sys
names = [c.split("|")[0] for c in sys.argv[1:]]
folders = [c.split("|", 1)[1] for c in sys.argv[1:]]
tables = []
for folder in folders:
    rows = {}
    try:
        with open(f"{folder}/validation.csv", newline="") as f:
            for r in csv.DictReader(f):
                key = (r["case"], r["comparison"])
                if r["metric"].startswith("failed"):
                    time = r["metric"].split("at t = ")[-1].split(" s")[0]
                    rows[key] = f"stopped at t = {time} s"
                else:
                    rows[key] = f"{float(r['value']):.3g}"
    except FileNotFoundError:
        pass
    tables.append(rows)
keys = []
for rows in tables:
    for k in rows:
        if k not in keys:
            keys.append(k)
print("| case | comparison | " + " | ".join(names) + " |")
print("|---|---|" + "---|" * len(folders))
for k in keys:
    print(f"| {k[0]} | {k[1]} | " + " | ".join(t.get(k, "not run") for t in tables) + " |")
PY
