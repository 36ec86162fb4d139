#!/usr/bin/env bash
# The main job on a bundled default: VILD (with SAC) learns Pendulum-v0 from the shipped diverse-quality
# dataset (one SAC expert as 10 demonstrators with Gaussian action noise sigma_k = 0.01 ... 1.0), prints the
# demonstrators ranked by their learned noise c_k next to their true noise and returns, the learned policy's
# return, and writes a report (runs/quickstart/report.json, copied to runs/quickstart_report.json) and the HTML
# report (runs/quickstart_report.html: learning curves, the learned c_k against sigma_k, the tables).
# About 3-4 minutes of training on 2 vCPUs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target vild
mkdir -p runs
"$BUILD_DIR/tools/vild" data info datasets/Pendulum-v0_gaussian.h5
"$BUILD_DIR/tools/vild" train --algo vild --rl sac --env Pendulum-v0 --demos datasets/Pendulum-v0_gaussian.h5 \
  --steps 15000 --seed 1 --out runs/quickstart
cp runs/quickstart/report.json runs/quickstart_report.json
"$BUILD_DIR/tools/vild" report runs/quickstart --out runs/quickstart_report.html --title "vild quickstart: VILD-SAC on Pendulum-v0"
echo "report: runs/quickstart_report.json, runs/quickstart_report.html"
