#!/usr/bin/env bash
# Bring your own turbine: the four commands of docs/own-turbine.md, from an OpenFAST deck
# to an estimator FMU and a closed-loop SSP.
#
#   bash examples/python/own_turbine.sh path/to/MyTurbine.fst [out-dir]
#
# 1. import the deck (ElastoDyn tower and blades, AeroDyn airfoils, ServoDyn/DISCON
#    settings) into a turbine file;
# 2. make a default calibration for it from the built-in simulator (as make-defaults does
#    for the shipped turbines; several minutes, progress bar);
# 3. package the estimator FMU from that calibration;
# 4. write the closed loop (plant FMU of the same turbine + the estimator FMU) as SSP.
# Then: examples/python/run_fmu.py on an OpenFAST run of the deck, or
#       examples/python/closed_loop.py on loop.ssp.
# fmu-tests/test_examples.py runs it on the IEA-3.4-130-RWT deck of ../shared.
set -euo pipefail
FST=${1:?usage: own_turbine.sh DECK.fst [OUT_DIR]}
OUT=${2:-own-turbine}
TOWERWSE=${TOWERWSE:-target/release/towerwse}
mkdir -p "$OUT"

"$TOWERWSE" import-turbine --fst "$FST" --out "$OUT/turbine.json"
"$TOWERWSE" make-defaults --turbine "$OUT/turbine.json" --out "$OUT/calibrations" \
    --report-dir "$OUT/report"
CAL=$(ls "$OUT"/calibrations/*.json | head -n 1)
"$TOWERWSE" build-fmu --calibration "$CAL" --out "$OUT/TowerWSE.fmu"
"$TOWERWSE" build-ssp --turbine "$OUT/turbine.json" --calibration "$CAL" --out "$OUT/loop.ssp"
echo "wrote $OUT/turbine.json, $CAL, $OUT/TowerWSE.fmu and $OUT/loop.ssp"
