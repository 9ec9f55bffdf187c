#!/usr/bin/env bash
# Sweep one cylinder-rig case (tests/tests/retarget_cylinder.rs) over sensor-noise
# seeds on all three diameters and count, over the hands and distal forearms (4
# channel runs per seed): settled within 2 s, within 3 s, mean of the last second
# within the band, and seeds on which all four settled within 2 s.
#
#   tests/rig_sweep.sh CASE SEED...
#   tests/rig_sweep.sh closing_reference_motor_lead_law $(seq 0 9)
#
# CASE is a test name without its `cylinder_<d>_m_` prefix. The rig's environment
# variables (RETARGET_CONFIG, RETARGET_REF, RETARGET_FRICTION, …) pass through.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 2 ]; then
    echo "usage: $0 CASE SEED..." >&2
    exit 2
fi
case_name=$1
shift
bin=$(cargo test --release -p hugbench-tests --test retarget_cylinder --no-run 2>&1 |
    grep -o 'target/release/deps/retarget_cylinder-[0-9a-f]*' | head -1)
if [ -z "$bin" ]; then
    echo "$0: could not build the rig" >&2
    exit 1
fi
for d in 0_25 0_35 0_45; do
    out=""
    for s in "$@"; do
        lines=$(RETARGET_SEED=$s "$bin" --ignored --exact "cylinder_${d}_m_${case_name}" --nocapture 2>&1 |
            grep -E '^cylinder|(hand|forearm_distal) +settle' || true)
        if ! grep -q settle <<<"$lines"; then
            echo "$0: no figures from cylinder_${d}_m_${case_name} (seed $s): is the name right?" >&2
            exit 1
        fi
        out+="seed $s"$'\n'"$lines"$'\n'
    done
    # Band: from the rig's own header line "cylinder D m: reference R raw, band ±B".
    awk -v d="${d/_/.}" '
        /^cylinder/ { b = $NF; gsub(/[^0-9.]/, "", b); band = b + 0 }
        /^seed/ { if (n == 4) all++; n = 0 }
        /settle/ {
            t = $3; e = $7
            if (e <= band) { mean++ }
            if (t != "never" && e <= band) {
                if (t <= 2) { two++; n++ }
                if (t <= 3) three++
            }
        }
        END {
            if (n == 4) all++
            printf "%s m: settled <=2 s %d, <=3 s %d, mean within band %d; seeds with all four <=2 s: %d\n",
                d, two, three, mean, all
        }' <<<"$out"
done
