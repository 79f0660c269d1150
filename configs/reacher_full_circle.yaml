# The reacher's models on starts they were not trained on, in the spirit of
# the paper's Experiment 2: q0 ~ U(-pi, pi) (start: full_circle) instead of
# U(-0.1, 0.1). The rotation to q0 = 0 maps every such start back to the
# training distribution's arm pose. Same policies as configs/reacher.yaml.
# Results: docs/results.md "Reacher".
# Run: build/bin/symx run configs/reacher_full_circle.yaml
env: {task: reacher, version: v5, start: full_circle, episodes: 100, seed: 1000}
models:
  reacher: ../models/reacher/*.pt
plugins:
  - {name: reflect, preset: reflection}                # obs 2 3 5 6 7 9, actions 0 1 negated
  - {name: rotate_base, preset: rotation}              # by -q0: the arm's first link to angle 0
  - {name: rotate_target, preset: rotation_target}     # by the target's azimuth: target on the x axis
  - {name: rot90, library: planar_rotation, params: {pairs: [0, 2, 4, 5, 8, 9], angle_deg: 90}}
  - {name: rot180, library: planar_rotation, params: {pairs: [0, 2, 4, 5, 8, 9], angle_deg: 180}}
  - {name: rot270, library: planar_rotation, params: {pairs: [0, 2, 4, 5, 8, 9], angle_deg: 270}}
policies:
  base: {candidates: []}
  reflection: {candidates: [reflect]}
  rotation: {candidates: [rotate_base]}
  rotation_target: {candidates: [rotate_target]}
  group: {candidates: [reflect, rotate_base, [rotate_base, reflect]]}
  rotations: {candidates: [rot90, rot180, rot270]}
baseline: base
# symx verify on this config checks each symmetry over 20 consecutive physics-driven steps
# (velocities included), not one: docs/verify.md
verify: {steps: 20}
output: ../results/reacher_full_circle
