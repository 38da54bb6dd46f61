#!/usr/bin/env bash
# The GPU solver's throughput against the CPU path on the same machine, one line each:
#   bench/gpu.sh [STEPS]        (builds the release binary first)
# Prints `meniscus bench` for 0.1 M, 1 M and 4 M particles on the GPU, and 0.1 M and 1 M on the CPU.
set -euo pipefail
cd "$(dirname "$0")/.."
steps="${1:-50}"
cargo build --release -p meniscus >/dev/null
bin=target/release/meniscus
for n in 100000 1000000 4000000; do
  "$bin" bench --device gpu --particles "$n" --steps "$steps"
done
for n in 100000 1000000; do
  "$bin" bench --device cpu --particles "$n" --steps "$steps"
done
