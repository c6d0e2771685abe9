#!/bin/sh
# usage: run_fuzz.sh FUZZER RUNS MAX_LEN SEED_CORPUS WORK_DIR
# Runs a libFuzzer target over a fixed number of inputs with a fixed seed,
# starting from the committed seed corpus (read only: new inputs go to
# WORK_DIR/corpus, emptied first, so every run starts from the same state).
# A crash, a sanitizer report, a leak or an input slower than 10 s fails;
# the input that did it is left in WORK_DIR (crash-*, timeout-*, leak-*).
set -eu
fuzzer=$1 runs=$2 max_len=$3 seeds=$4 work=$5
[ -x "$fuzzer" ] || { echo "$fuzzer is missing (the fuzz.build test makes it)" >&2; exit 1; }
[ -d "$seeds" ] && [ -n "$(ls "$seeds")" ] || { echo "no seed corpus in $seeds" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work/corpus"
exec "$fuzzer" -runs="$runs" -seed=1 -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" "$seeds"
