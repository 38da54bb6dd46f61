#!/usr/bin/env bash
# Extracts SPlisHSPlasH's example scenes DamBreakModel.json, DoubleDamBreak.json and Emitter.json from the pysplishsplash
# wheel on PyPI into DIR (default: target/splishsplash-scenes). They are not committed: they are
# SPlisHSPlasH's files, under its licence. Prints DIR. Usage: tests/fetch_splishsplash_scenes.sh [DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-target/splishsplash-scenes}"
mkdir -p "$dir"
if [ -f "$dir/DamBreakModel.json" ] && [ -f "$dir/DoubleDamBreak.json" ] && [ -f "$dir/Emitter.json" ]; then
  echo "$dir"
  exit 0
fi
wheels="$(mktemp -d)"
trap 'rm -rf "$wheels"' EXIT
python3 -m pip download --quiet --disable-pip-version-check --no-deps --only-binary=:all: \
  --python-version 3.11 --platform manylinux_2_28_x86_64 pysplishsplash -d "$wheels" >&2
python3 - "$wheels" "$dir" <<'PY'
import pathlib, sys, zipfile
wheels, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
wheel = next(wheels.glob("pysplishsplash-*.whl"))
wanted = {"DamBreakModel.json", "DoubleDamBreak.json", "Emitter.json"}
with zipfile.ZipFile(wheel) as z:
    for name in z.namelist():
        if "/Scenes/" in name and name.rsplit("/", 1)[-1] in wanted:
            (out / name.rsplit("/", 1)[-1]).write_bytes(z.read(name))
missing = [w for w in wanted if not (out / w).exists()]
sys.exit(f"not in {wheel.name}: {missing}" if missing else 0)
PY
echo "$dir"
