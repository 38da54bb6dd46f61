#!/usr/bin/env bash
# Extracts SPlisHSPlasH's example scenes (data/Scenes/*.json) and the models they use (data/models/*) from the
# pysplishsplash wheel on PyPI into DIR/Scenes and DIR/models (default DIR: target/splishsplash-data), keeping
# the scenes' relative paths (../models/...) valid. They are not committed: they are SPlisHSPlasH's files, under
# its licence. Prints DIR/Scenes. Usage: tests/fetch_splishsplash_scenes.sh [DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-target/splishsplash-data}"
if [ -f "$dir/Scenes/DamBreakModel.json" ] && [ -f "$dir/Scenes/DoubleDamBreak.json" ] && [ -f "$dir/models/UnitBox.obj" ]; then
  echo "$dir/Scenes"
  exit 0
fi
mkdir -p "$dir/Scenes" "$dir/models"
wheels="$(mktemp -d)"
trap 'rm -rf "$wheels"' EXIT
python3 -m pip download --quiet --disable-pip-version-check --no-deps --only-binary=:all: \
  --python-version 3.11 --platform manylinux_2_28_x86_64 pysplishsplash -d "$wheels" >&2
python3 - "$wheels" "$dir" <<'PY'
import pathlib, sys, zipfile
wheels, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
wheel = next(wheels.glob("pysplishsplash-*.whl"))
with zipfile.ZipFile(wheel) as z:
    for name in z.namelist():
        parts = name.split("/")
        if len(parts) >= 3 and parts[-3] == "data" and parts[-2] in ("Scenes", "models") and parts[-1]:
            if parts[-2] == "models" or parts[-1].endswith(".json"):
                (out / parts[-2] / parts[-1]).write_bytes(z.read(name))
missing = [w for w in ("Scenes/DamBreakModel.json", "Scenes/DoubleDamBreak.json", "models/UnitBox.obj")
           if not (out / w).exists()]
sys.exit(f"not in {wheel.name}: {missing}" if missing else 0)
PY
echo "$dir/Scenes"
