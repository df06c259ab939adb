#!/usr/bin/env bash
# Instructions per FMU communication step (fmi2SetReal of 3 inputs, fmi2DoStep, fmi2GetReal
# of 4 outputs), counted by callgrind, for the estimator's runtime library on the shipped
# default calibrations and on any calibration folders given, beside the trivial FMU
# (benches/support/trivial_fmu.c). Instruction counts are repeatable on a loaded machine,
# where the wall-clock bench (benches/fmu_step.rs) is not.
#
#   scripts/callgrind-step.sh [LIBRARY [DIR[:METHOD]...]]
#
# LIBRARY defaults to target/fmu/libtowerwse.so (cargo build --profile fmu --lib
# --no-default-features); each DIR holds a calibration.json, run with its own thrust
# estimator or METHOD (1 kf_rls, 2 akf, 3 fused). Needs valgrind and cc.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
lib=$(realpath "${1:-$root/target/fmu/libtowerwse.so}")
shift || true
n=${CYCLES:-10000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cc -O2 -o "$work/driver" "$root/benches/support/cycle_driver.c" -ldl -lm
cc -O2 -shared -fPIC -o "$work/libtrivial.so" "$root/benches/support/trivial_fmu.c"
guid=$(strings -a "$lib" | grep -oE '\{[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}\}' | head -1)

count() { # NAME ARGS...: instructions per cycle
    local name=$1
    shift
    valgrind --tool=callgrind --toggle-collect=run_cycles --callgrind-out-file="$work/out" \
        "$work/driver" "$@" 2>"$work/log" >/dev/null || { cat "$work/log"; exit 1; }
    local ir
    ir=$(grep -oE 'Collected : [0-9]+' "$work/log" | grep -oE '[0-9]+$')
    printf '%-40s %8.0f\n' "$name" "$(echo "$ir / $n" | bc -l)"
}

printf '%-40s %8s\n' "case" "Ir/cycle"
count "trivial (y = k u)" "$work/libtrivial.so" "$n"
for t in windpact-1.5mw nrel-5mw; do
    mkdir -p "$work/$t"
    cp "$root/calibrations/$t.json" "$work/$t/calibration.json"
    count "$t default (akf)" "$lib" "$n" "$work/$t" "$guid" 2
    count "$t default, kf-rls" "$lib" "$n" "$work/$t" "$guid" 1
done
for arg in "$@"; do
    d=${arg%%:*}
    m=$([[ $arg == *:* ]] && echo "${arg##*:}" || echo 0)
    count "$(basename "$d")" "$lib" "$n" "$(realpath "$d")" "$guid" "$m"
done
