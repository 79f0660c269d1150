# The paper's Experiment 2 ("unseen task"): every episode starts with a random
# base angle q1 ~ U(-pi, pi). The Experiment 1 models run under base, rotation
# and reflection; the models trained on this random start ("Trained Random")
# run under base, for comparison. As in experiment1.yaml, the policies after
# the paper's three go beyond it (Experiment 1 models only).
# Run: build/bin/symx run configs/experiment2.yaml
env: {task: widowx_reach, start: random_base, base_range: [-3.141592653589793, 3.141592653589793],
      episodes: 100, seed: 2000}
models:
  exp1: ../models/exp1/*.pt
  trained_random: ../models/random/*.pt
plugins:
  - {name: reflect_y, library: reflection, params: {obs_negate: [1, 4, 7, 9], action_negate: [0]}}
  - {name: rotate_base, preset: rotation}
  - {name: full_mirror, library: reflection, params: {obs_negate: [1, 4, 7, 9, 13], action_negate: [0, 4]}}
  - {name: rot90, preset: rotation, params: {angle_deg: 90}}
  - {name: rot180, preset: rotation, params: {angle_deg: 180}}
  - {name: rot270, preset: rotation, params: {angle_deg: 270}}
policies:
  # the paper's comparison
  base: {candidates: []}
  rotation: {candidates: [rotate_base], models: [exp1]}
  reflection: {candidates: [reflect_y], models: [exp1]}
  # beyond the paper
  full_mirror: {candidates: [full_mirror], models: [exp1]}
  group: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]], models: [exp1]}
  rotations: {candidates: [rotate_base, rot90, rot180, rot270], models: [exp1]}
  group_average: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]], choose: average, models: [exp1]}
  rotations_average: {candidates: [rotate_base, rot90, rot180, rot270], choose: average, models: [exp1]}
  group_average_unclipped: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]], choose: average_unclipped, models: [exp1]}
  rotations_average_unclipped: {candidates: [rotate_base, rot90, rot180, rot270], choose: average_unclipped, models: [exp1]}
baseline: base
output: ../results/experiment2
