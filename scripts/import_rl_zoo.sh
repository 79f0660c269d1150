#!/usr/bin/env bash
# Imports RL Zoo's own Pendulum-v1 models (tests/data/sb3/, see its ATTRIBUTION.md)
# into symx's model contract, for configs/pendulum.yaml:
#   models/pendulum/rl_zoo_a2c.pt (+ .json)  A2C, with its VecNormalize statistics inside
#   models/pendulum/rl_zoo_sac.pt (+ .json)  SAC, with q(obs, act) (choose: q)
# Usage: scripts/import_rl_zoo.sh [path/to/symx]   (default: build/bin/symx)
set -euo pipefail
cd "$(dirname "$0")/.."
symx=${1:-build/bin/symx}
data=tests/data/sb3
mkdir -p models/pendulum
"$symx" import sb3 "$data/rl_zoo_a2c_Pendulum-v1/Pendulum-v1.zip" \
  --vecnormalize "$data/rl_zoo_a2c_Pendulum-v1/vecnormalize.pkl" -o models/pendulum/rl_zoo_a2c.pt
"$symx" import sb3 "$data/rl_zoo_sac_Pendulum-v1/Pendulum-v1.zip" -o models/pendulum/rl_zoo_sac.pt
