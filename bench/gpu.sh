#!/usr/bin/env bash
# The GPU solver's throughput against the CPU path on the same machine, one line each:
#   bench/gpu.sh [STEPS]        (builds the release binary first)
# Prints `meniscus bench` for 0.1 M, 1 M and 4 M particles on the GPU, and 0.1 M and 1 M on the CPU, the steps
# drawn as the viewer draws them at 1 M, then the wall time of a GPU run writing 10 and 100 frames per second.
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
# The viewer's target (>= 30 steps/s with 1 M particles drawn): each step drawn at 1280x720 from the solver's
# buffers on its own device, against steps alone and against drawing particles copied back.
"$bin" bench --device gpu --draw --particles 1000000 --steps "$steps"
# What frames cost while the GPU steps (their particles are copied back asynchronously, docs/gpu.md): the built-in
# dam break at r = 2.5 mm (about 230 k particles) to 0.1 s, writing 10 and 100 frames per second.
scene="$(mktemp -d)/dam_break_fine.toml"
sed 's/^particle_radius = 0.0075/particle_radius = 0.0025/' scenes/dam_break.toml > "$scene"
for fps in 10 100; do
  out="$(mktemp -d)"
  TIMEFORMAT="fps $fps: %R s wall"
  time "$bin" run "$scene" --device gpu --until "${UNTIL:-0.1}" --fps "$fps" --format ply --out "$out" -q
  rm -rf "$out"
done
