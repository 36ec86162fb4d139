#!/usr/bin/env bash
# The main job on a bundled default. Today: gym's heuristic LunarLander controller playing 10 seeded episodes,
# with returns and a JSON report. It becomes VILD learning from shipped diverse-quality demonstrations
# (see README.md, "Status").
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target vild
mkdir -p runs
"$BUILD_DIR/tools/vild" envs
"$BUILD_DIR/tools/vild" demo --episodes 10 --seed 0 --report runs/quickstart_report.json
