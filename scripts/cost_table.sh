#!/usr/bin/env bash
# The cost of each SPH model at the paper's resolution as instructions counted by callgrind
# (docs/fidelity.md, "Cost"): deterministic, unlike wall time on a shared machine. Each model
# runs `slosh --threads 1 bench-one` (the same simulated time of the paper's roll at ω_1) under
# valgrind; one Markdown row per model, the ratio against the first (the paper's model).
#
#   scripts/cost_table.sh                  (needs valgrind; about a minute per model)
#   SIM_TIME=0.05 SLOSH=target/release/slosh scripts/cost_table.sh
set -euo pipefail
cd "$(dirname "$0")/.."
slosh=${SLOSH:-target/release/slosh}
sim_time=${SIM_TIME:-0.05}
command -v valgrind >/dev/null || { echo "valgrind is needed (apt-get install valgrind)" >&2; exit 1; }
models=(
    "repulsive, cubic (the paper's)|--walls repulsive"
    "dummy, cubic|--walls dummy"
    "dummy, cubic, smooth wall pressure|--walls dummy --wall-pressure-force smooth"
    "dummy, cubic, smooth wall pressure, δ = 0.1|--walls dummy --wall-pressure-force smooth --diffusion 0.1"
    "dummy, Wendland C2 (h = 2 dp)|--walls dummy --kernel wendland-c2"
    "dummy, Wendland C2 (h = 2 dp), δ = 0.1|--walls dummy --kernel wendland-c2 --diffusion 0.1"
    "dummy, Wendland C2 (h = 1.6 dp)|--walls dummy --kernel wendland-c2 --smoothing-ratio 1.6"
    "dummy, Wendland C2 (h = 1.6 dp), δ = 0.1|--walls dummy --kernel wendland-c2 --smoothing-ratio 1.6 --diffusion 0.1"
)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "| model | instructions | ratio | mean Δt | neighbours per particle |"
echo "|---|---|---|---|---|"
first=""
for entry in "${models[@]}"; do
    name=${entry%%|*}
    flags=${entry#*|}
    # shellcheck disable=SC2086
    valgrind --tool=callgrind --callgrind-out-file="$work/out" "$slosh" --threads 1 bench-one \
        --particles 2519 --sim-time "$sim_time" --warmup-steps 5 $flags \
        >"$work/row" 2>"$work/log"
    instructions=$(grep -m1 "^summary:" "$work/out" | awk '{print $2}')
    first=${first:-$instructions}
    # The bench row: mean Δt is field 5, neighbours per particle field 11.
    row=$(tail -1 "$work/row")
    dt=$(echo "$row" | cut -d, -f5)
    neighbours=$(echo "$row" | cut -d, -f11)
    ratio=$(python3 -c "print(f'{$instructions / $first:.2f}')")
    echo "| $name | $instructions | $ratio | $dt s | $neighbours |"
done
