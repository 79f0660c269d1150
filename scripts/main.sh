#!/usr/bin/env bash
# Quick start 1: installs what is missing, builds, and runs the main job: the
# paper's Experiment 1 on the shipped models (results in results/experiment1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/bin/symx run configs/experiment1.yaml
