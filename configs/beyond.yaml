# Beyond the paper, on the Experiment 1 models and the random-start task of
# Experiment 2: the full group of reflection and rotation, several rotation
# alternatives at once (-q1 and fixed 90/180/270 degrees), and choosing by
# value versus averaging the mapped-back actions. Nothing here is compiled:
# the same two plugin libraries serve every alternative.
# Run: build/bin/symx run configs/beyond.yaml
env: {task: widowx_reach, start: random_base, episodes: 100, seed: 2000}
models:
  exp1: ../models/exp1/*.pt
plugins:
  - {name: reflect_y, library: reflection}
  - {name: full_mirror, library: reflection, params: {obs_negate: [1, 4, 7, 9, 13], action_negate: [0, 4]}}
  - {name: rotate_base, library: rotation}
  - {name: rot90, library: rotation, params: {angle_deg: 90}}
  - {name: rot180, library: rotation, params: {angle_deg: 180}}
  - {name: rot270, library: rotation, params: {angle_deg: 270}}
policies:
  base: {candidates: []}
  rotation: {candidates: [rotate_base]}
  reflection: {candidates: [reflect_y]}
  full_mirror: {candidates: [full_mirror]}
  group: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]]}
  rotations: {candidates: [rotate_base, rot90, rot180, rot270]}
  group_average: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]], choose: average}
  rotations_average: {candidates: [rotate_base, rot90, rot180, rot270], choose: average}
baseline: base
output: ../results/beyond
