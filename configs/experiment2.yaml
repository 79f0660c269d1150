# The paper's Experiment 2 ("unseen task"): every episode starts with a random
# base angle q1 ~ U(-pi, pi). The Experiment 1 models run under base, rotation
# and reflection; the models trained on this random start ("Trained Random")
# run under base, for comparison. Run: build/bin/symx run configs/experiment2.yaml
env: {task: widowx_reach, start: random_base, base_range: [-3.141592653589793, 3.141592653589793],
      episodes: 100, seed: 2000}
models:
  exp1: ../models/exp1/*.pt
  trained_random: ../models/random/*.pt
plugins:
  - {name: reflect_y, library: reflection, params: {obs_negate: [1, 4, 7, 9], action_negate: [0]}}
  - {name: rotate_base, library: rotation}
policies:
  base: {candidates: []}
  rotation: {candidates: [rotate_base], models: [exp1]}
  reflection: {candidates: [reflect_y], models: [exp1]}
baseline: base
output: ../results/experiment2
