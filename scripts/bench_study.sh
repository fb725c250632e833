#!/usr/bin/env bash
# Times a small study (2 depths × 4 frequencies of a 0.2 m tank, coarse) with one process
# (--threads 1) and with `mpirun -np 2` and `-np 3` (one and two workers, each --threads 1),
# and prints the cost model of docs/cluster.md beside each: max(t_1, Σ t_k / W), the t_k
# being the points' own wall times from study.csv, and the overhead per point.
# Needs a build with `--features mpi` (target/release/slosh) and mpirun.
set -euo pipefail
cd "$(dirname "$0")/.."
slosh=${SLOSH:-target/release/slosh}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$slosh" case | sed -e 's/^breadth = .*/breadth = 0.2/' \
    -e 's/^particle_spacing = .*/particle_spacing = 0.005/' \
    -e 's/^boundary_spacing = .*/boundary_spacing = 0.005/' \
    -e 's/^settling_time = .*/settling_time = 0.3/' > "$work/case.toml"
cat > "$work/study.toml" <<'STUDY'
case = "case.toml"
[axes]
"liquid.depth" = [0.025, 0.03]
"motion.omega" = [10.0, 12.0, 16.0, 20.0]
STUDY
root=()
[ "$(id -u)" = 0 ] && root=(--allow-run-as-root)
echo "| run | workers | measured (s) | predicted max(t_1, Σt/W) (s) | overhead per point (s) |"
echo "|---|---|---|---|---|"
for ranks in 1 2 3; do
    out="$work/out$ranks"
    start=$(date +%s.%N)
    if [ "$ranks" = 1 ]; then
        "$slosh" --threads 1 study "$work/study.toml" --out "$out" > /dev/null
        workers=1; label="one process"
    else
        mpirun -np "$ranks" --oversubscribe "${root[@]}" "$slosh" --threads 1 \
            study "$work/study.toml" --out "$out" > /dev/null
        workers=$((ranks - 1)); label="mpirun -np $ranks"
    fi
    end=$(date +%s.%N)
    # wall_seconds is the last column of study.csv: each point's run, settling excluded.
    awk -F, -v start="$start" -v end="$end" -v w="$workers" -v label="$label" 'NR > 1 {
            t = $NF; sum += t; n += 1; if (t > longest) longest = t }
        END {
            measured = end - start; predicted = (longest > sum / w) ? longest : sum / w
            printf "| %s | %d | %.1f | %.1f | %.2f |\n", label, w, measured, predicted, (measured - predicted) / n * w
        }' "$out/study.csv"
done
