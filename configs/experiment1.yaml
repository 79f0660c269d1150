# The paper's Experiment 1: the Experiment 1 models (trained on the fixed
# start) under the base, rotation and reflection policies, 100 episodes per
# policy per model, fixed start. The policies after those three go beyond the
# paper, in the same tables and figures: the full mirror (also q5), the full
# group of reflection and rotation, several rotation alternatives at once, and
# averaging the mapped-back actions (clipped to the action bounds, or raw)
# instead of choosing by value. Nothing is
# compiled for any of them: two plugin libraries serve every alternative.
# Run: build/bin/symx run configs/experiment1.yaml
env: {task: widowx_reach, start: fixed, episodes: 100, seed: 1000}
models:
  exp1: ../models/exp1/*.pt
plugins:
  - {name: reflect_y, library: reflection, params: {obs_negate: [1, 4, 7, 9], action_negate: [0]}}
  - {name: rotate_base, preset: rotation}
  - {name: full_mirror, library: reflection, params: {obs_negate: [1, 4, 7, 9, 13], action_negate: [0, 4]}}
  - {name: rot90, preset: rotation, params: {angle_deg: 90}}
  - {name: rot180, preset: rotation, params: {angle_deg: 180}}
  - {name: rot270, preset: rotation, params: {angle_deg: 270}}
policies:
  # the paper's three
  base: {candidates: []}
  rotation: {candidates: [rotate_base]}
  reflection: {candidates: [reflect_y]}
  # beyond the paper
  full_mirror: {candidates: [full_mirror]}
  group: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]]}
  rotations: {candidates: [rotate_base, rot90, rot180, rot270]}
  group_average: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]], choose: average}
  rotations_average: {candidates: [rotate_base, rot90, rot180, rot270], choose: average}
  group_average_unclipped: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]], choose: average_unclipped}
  rotations_average_unclipped: {candidates: [rotate_base, rot90, rot180, rot270], choose: average_unclipped}
baseline: base
output: ../results/experiment1
