#!/usr/bin/env bash
# Side-by-side: SPlisHSPlasH's own DamBreakModel.json (DFSPH) against Meniscus's DFSPH on the same scene.
#
#   bench/splishsplash.sh [threads] [stop_at_coarse] [stop_at_fine]      (defaults: 2 threads, 3 s, 1 s)
#   RADII=0.0125 bench/splishsplash.sh 2 3 0.5                            (only the fine radius)
#   REPEAT=3 bench/splishsplash.sh 2 3 0.5                                (3 interleaved pairs per radius)
#
# Installs the `pysplishsplash` wheel from PyPI into bench/.work/venv (gitignored), runs its `splash` tool
# headless at particle radius 0.025 m (6859 particles) and 0.0125 m (59319), then
# `crates/meniscus-sph/examples/dam_break_bench.rs` with the same radius, container, fluid block, maximum
# density error (0.05 %), divergence error (0.1 %), iteration limits, CFL (SPlisHSPlasH cflFactor 1 = Meniscus
# cfl_factor 0.4), maximum time step (5 ms) and viscosity (ν = 0.01 m²/s, "Standard" = Meniscus's Laplacian).
# Differences that remain: SPlisHSPlasH uses volume maps for the walls (Bender et al. 2019), Meniscus uses Akinci
# boundary particles; SPlisHSPlasH computes in double precision, Meniscus in single.
#
# Compared times are the simulation loops (SPlisHSPlasH's "Time sum: SimStep", Meniscus's loop wall time),
# without start-up; whole-process wall times are printed too. Other processes on the machine add noise: the
# two runs of each radius go back to back. With REPEAT=N the pair runs N times, interleaved, and the last line
# per radius compares the fastest run of each code (noise only ever adds time, so the minimum is the best
# estimate of each code's own speed).
set -euo pipefail

THREADS=${1:-2}
STOP_COARSE=${2:-3}
STOP_FINE=${3:-1}
# shellcheck source=bench/splishsplash_venv.sh
source "$(dirname "$0")/splishsplash_venv.sh"
SCENE=$(find "$VENV" -name DamBreakModel.json -path '*Scenes*' | head -1)
[ -n "$SCENE" ] || { echo "DamBreakModel.json not found in the pysplishsplash wheel" >&2; exit 1; }
SCENE=$(cd "$(dirname "$SCENE")" && pwd)/$(basename "$SCENE")

(cd "$ROOT" && cargo build --release --quiet -p meniscus-sph --example dam_break_bench)
MENISCUS="$ROOT/target/release/examples/dam_break_bench"

# The wheel bundles a libGLdispatch that clashes with the system libGLX; preload the system one.
GLD=/lib/x86_64-linux-gnu/libGLdispatch.so.0

run_pair() {
    local radius=$1 stop=$2
    local out="$WORK/out_$radius" log="$WORK/splash_$radius.log"
    # `--param particleRadius:...` is not applied to the fluid sampling, so write a copy of the scene with the
    # radius changed, next to the original (its mesh paths are relative to the scene file).
    local scene="${SCENE%.json}_r$radius.json"
    sed -E "s/\"particleRadius\": *[0-9.]+/\"particleRadius\": $radius/" "$SCENE" > "$scene"
    rm -rf "$out"
    local t0 t1
    t0=$(date +%s.%N)
    OMP_NUM_THREADS=$THREADS LD_PRELOAD=$GLD "$VENV/bin/splash" --no-gui --no-initial-pause --stopAt "$stop" \
        --output-dir "$out" "$scene" > "$log" 2>&1
    t1=$(date +%s.%N)
    local s_wall s_sim s_iter s_iterv s_dt s_total s_n
    s_wall=$(echo "$t1 - $t0" | bc)
    s_sim=$(grep -m1 'Time sum: SimStep' "$log" | awk '{print $4 / 1000}')
    s_iter=$(grep -m1 'Average number: DFSPH - iterations:' "$log" | awk '{print $NF}')
    s_iterv=$(grep -m1 'Average number: DFSPH - iterationsV:' "$log" | awk '{print $NF}')
    s_dt=$(grep -m1 'Average number: Time step size' "$log" | awk '{print $NF}')
    s_total=$(grep -m1 'Total number: Time step size' "$log" | awk '{print $NF}')
    s_n=$(grep -m1 'Number of fluid particles' "$log" | awk '{print $NF}')
    local m_line m_stats m_sim
    m_line=$("$MENISCUS" "$radius" "$stop" "$THREADS" 0.0005)
    m_stats=$(echo "$m_line" | tail -1)
    m_sim=$(echo "$m_stats" | awk '{print $2}')
    echo "== radius $radius m, stopAt $stop s, $THREADS threads"
    echo "SPlisHSPlasH: $s_n particles, $(echo "$s_total / $s_dt" | bc -l | xargs printf '%.0f') steps, avg pressure iterations $s_iter, divergence $s_iterv, sim $s_sim s, process wall $s_wall s"
    echo "$m_line" | sed 's/^/Meniscus: /'
    echo "speed-up (SPlisHSPlasH SimStep / Meniscus loop): $(echo "$s_sim / $m_sim" | bc -l | xargs printf '%.2f')x"
    PAIR_TIMES="$s_sim $m_sim"
}

# Runs `run_pair` REPEAT times for one radius; with more than one run, prints the ratio of the minima.
repeat_pair() {
    local radius=$1 stop=$2 k best_s="" best_m="" s m
    for k in $(seq "${REPEAT:-1}"); do
        run_pair "$radius" "$stop"
        read -r s m <<< "$PAIR_TIMES"
        if [ -z "$best_s" ] || [ "$(echo "$s < $best_s" | bc)" = 1 ]; then best_s=$s; fi
        if [ -z "$best_m" ] || [ "$(echo "$m < $best_m" | bc)" = 1 ]; then best_m=$m; fi
    done
    if [ "${REPEAT:-1}" -gt 1 ]; then
        echo "== radius $radius m: fastest of $REPEAT runs: SPlisHSPlasH $best_s s, Meniscus $best_m s," \
            "speed-up $(echo "$best_s / $best_m" | bc -l | xargs printf '%.2f')x"
    fi
}

RADII=${RADII:-"0.025 0.0125"}
for radius in $RADII; do
    if [ "$radius" = 0.025 ]; then repeat_pair "$radius" "$STOP_COARSE"; else repeat_pair "$radius" "$STOP_FINE"; fi
done
