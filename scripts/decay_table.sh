#!/usr/bin/env bash
# The free-decay table of docs/convergence.md ("Free decay"): `slosh decay` on the paper's case
# at each resolution and wall model, the boundary spacing scaled with dp as in the convergence
# table (3.0 mm at 2.8 mm), at roll amplitude AMPLITUDE (degrees, default 1). Prints one
# Markdown row per run; each run's folder is kept in OUT_DIR.
#
#   scripts/decay_table.sh [OUT_DIR] [DP_M ...]     (default slosh-decay-table, 0.0028 0.002 0.0014)
#   AMPLITUDE=6 SLOSH=target/release/slosh scripts/decay_table.sh out 0.005
#   WALLS=dummy THREADS=1 scripts/decay_table.sh out 0.0014   (one wall model, one thread: two
#                                                              such jobs share 2 cores best)
#   ALPHA=0.04 SPH_EXTRA='wall_slip = "no-slip"' WALLS=dummy scripts/decay_table.sh out 0.0028
#       (the artificial viscosity's α in place of the case's 0.02, and [sph] lines that replace
#       the case's line of the same key or are added; several separated by ';')
#   CASE=cases/paper_dummy_wendland.toml WALLS=dummy scripts/decay_table.sh out 0.0028
#       (another base case than cases/paper.toml)
#   DECAY_ARGS='--skip-extrema 0' scripts/decay_table.sh out 0.0028
#       (more options of `slosh decay`, separated by spaces)
#
# Cost: about 2 (repulsive) and 4 (dummy) times a 10-period `slosh run` at ω_1 at each dp
# (19.5 periods and the settling), on 2 cores roughly 6 and 12 minutes at 2.8 mm.
set -euo pipefail
cd "$(dirname "$0")/.."
slosh=${SLOSH:-target/release/slosh}
amplitude=${AMPLITUDE:-1}
work=${1:-slosh-decay-table}
shift || true
spacings=${*:-0.0028 0.002 0.0014}
wall_models=${WALLS:-repulsive dummy}
alpha=${ALPHA:-}
base_case=${CASE:-cases/paper.toml}
sph_extra=${SPH_EXTRA:-}
read -r -a decay_args <<< "${DECAY_ARGS:-}"
threads=(${THREADS:+--threads "$THREADS"})
mkdir -p "$work"
value() { awk -F' = ' -v key="$1" '$1 == key { print $2; exit }' "$2"; }
echo "| dp (mm) | walls | θa (°) | ω_d (rad/s) | ω_d/ω_1 | ζ | extrema fitted | laminar ζ | bulk ζ, α h c_s/8 | bulk ζ, α h c_s/16 | no-slip bottom ζ, α h c_s/8 | no-slip bottom ζ, α h c_s/16 | wall s |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for dp in $spacings; do
    boundary=$(awk -v dp="$dp" 'BEGIN { printf "%.6g", dp * 3.0 / 2.8 }')
    for walls in $wall_models; do
        dir="$work/dp-$dp-$walls"
        mkdir -p "$dir"
        sed -e "s/^particle_spacing = [0-9.e-]*/particle_spacing = $dp/" \
            -e "s/^boundary_spacing = [0-9.e-]*/boundary_spacing = $boundary/" \
            ${alpha:+-e "s/^viscosity_alpha = [0-9.e-]*/viscosity_alpha = $alpha/"} \
            "$base_case" > "$dir/input.toml"
        # In [sph]: the wall model and the extra lines after the header, the case's lines of
        # the same keys dropped.
        awk -v extra="walls = \"$walls\"${sph_extra:+;$sph_extra}" '
            BEGIN { n = split(extra, lines, ";")
                    for (k = 1; k <= n; k++) { key = lines[k]; sub(/ *=.*/, "", key)
                                               sub(/^ */, "", key); keys[key] = 1 } }
            /^\[/ { in_sph = ($0 == "[sph]") }
            { key = $0; sub(/ *=.*/, "", key) }
            !(in_sph && (key in keys)) { print }
            $0 == "[sph]" { for (k = 1; k <= n; k++) { line = lines[k]; sub(/^ */, "", line); print line } }
        ' "$dir/input.toml" > "$dir/input.tmp" && mv "$dir/input.tmp" "$dir/input.toml"
        if ! "$slosh" "${threads[@]}" decay "$dir/input.toml" --amplitude "$amplitude" --out "$dir" \
            ${decay_args[@]+"${decay_args[@]}"} \
            > "$dir/decay.log" 2>&1; then
            echo "| $(awk -v d="$dp" 'BEGIN { print d * 1000 }') | $walls | $amplitude | failed: $(tail -n 1 "$dir/decay.log") | | | | | | | | | |"
            continue
        fi
        t="$dir/decay.toml"
        printf '| %s | %s | %s | %.4f | %.4f | %.4f | %s | %.5f | %.5f | %.5f | %s | %s | %.0f |\n' \
            "$(awk -v d="$dp" 'BEGIN { print d * 1000 }')" "$walls" "$amplitude" \
            "$(value damped_frequency_rad_per_s "$t")" "$(value damped_over_linear "$t")" \
            "$(value damping_ratio "$t")" "$(value extrema_fitted "$t")" \
            "$(value laminar "$t")" "$(value bulk_artificial "$t")" \
            "$(value bulk_artificial_approaching_only "$t")" \
            "$(value no_slip_bottom_artificial "$t" | awk '{ printf "%.5f", $1 } END { if (NR == 0) printf "–" }')" \
            "$(value no_slip_bottom_artificial_approaching_only "$t" | awk '{ printf "%.5f", $1 } END { if (NR == 0) printf "–" }')" \
            "$(value wall_seconds "$t")"
    done
done
