# The paper's Experiment 1: the Experiment 1 models (trained on the fixed
# start) under the base, rotation and reflection policies, 100 episodes per
# policy per model, fixed start. Run: build/bin/symx run configs/experiment1.yaml
env: {task: widowx_reach, start: fixed, episodes: 100, seed: 1000}
models:
  exp1: ../models/exp1/*.pt
plugins:
  - {name: reflect_y, library: reflection, params: {obs_negate: [1, 4, 7, 9], action_negate: [0]}}
  - {name: rotate_base, library: rotation}
policies:
  base: {candidates: []}
  rotation: {candidates: [rotate_base]}
  reflection: {candidates: [reflect_y]}
baseline: base
output: ../results/experiment1
