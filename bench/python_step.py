"""Step cost of `world.step()` from Python against `meniscus bench` (Rust) on the same scene and particle count,
and the cost of the numpy arrays. Interleaves the runs and reports the fastest of each kind.

    python3 bench/python_step.py --bin target/release/meniscus --particles 59000 --steps 100 --threads 2 --rounds 3

The Python run mirrors the CLI's: the built-in dam break with its radius scaled by (natural count / particles)^(1/3),
20 warm-up steps, then `--steps` timed steps (the CLI also rebuilds the neighbour grid `--steps` times in between,
untimed). `+positions` reads `world.positions` once before the timed steps, so every step also refreshes that array.
"""

import argparse
import re
import subprocess
import time

import numpy as np

import meniscus


def scene_for(particles):
    scene = meniscus.Scene.builtin("dam_break")
    natural = meniscus.World(scene).particle_count
    scale = np.float32((natural / particles) ** (1.0 / 3.0))
    scene.particle_radius = float(np.float32(scene.particle_radius) * scale)  # f32 product, as the CLI computes it
    return scene


def python_ms(scene, steps, threads, read_positions):
    world = meniscus.World(scene, threads=threads)
    for _ in range(20):
        world.step()
    if read_positions:
        world.positions
    started = time.perf_counter()
    for _ in range(steps):
        world.step()
    return 1e3 * (time.perf_counter() - started) / steps, world.particle_count


def cli_ms(binary, particles, steps, threads):
    out = subprocess.run(
        [binary, "bench", "--particles", str(particles), "--steps", str(steps), "--threads", str(threads)],
        capture_output=True, text=True, check=True,
    ).stdout
    count = int(re.search(r"(\d+) particles", out).group(1))
    return float(re.search(r"whole step:\s+([\d.]+) ms/step", out).group(1)), count


def array_costs(scene, threads):
    world = meniscus.World(scene, threads=threads)
    world.step()
    started = time.perf_counter()
    world.positions  # first access: allocate the mirror and copy once
    first = time.perf_counter() - started
    started = time.perf_counter()
    for _ in range(10000):
        world.positions
    again = (time.perf_counter() - started) / 10000
    started = time.perf_counter()
    for _ in range(100):
        np.array(world.positions)
    copy = (time.perf_counter() - started) / 100
    return first, again, copy


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release/meniscus")
    ap.add_argument("--particles", type=int, default=59000)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    scene = scene_for(a.particles)
    runs = {"cli": [], "python": [], "python+positions": []}
    counts = set()
    for r in range(a.rounds):
        for kind in runs:
            if kind == "cli":
                ms, n = cli_ms(a.bin, a.particles, a.steps, a.threads)
            else:
                ms, n = python_ms(scene, a.steps, a.threads, kind == "python+positions")
            runs[kind].append(ms)
            counts.add(n)
            print(f"round {r}: {kind:17s} {ms:8.3f} ms/step ({n} particles)", flush=True)
    best = {k: min(v) for k, v in runs.items()}
    for k, v in best.items():
        print(f"fastest {k:17s} {v:8.3f} ms/step ({100 * (v / best['cli'] - 1):+.2f} % vs cli)")
    first, again, copy = array_costs(scene, a.threads)
    print(f"world.positions: first access {1e3 * first:.3f} ms, later accesses {1e6 * again:.2f} µs, "
          f"np.array(world.positions) copy {1e3 * copy:.3f} ms; particle counts {sorted(counts)}")


if __name__ == "__main__":
    main()
