# The reacher (issue 13; Gymnasium Reacher-v5 in MuJoCo, a torque-driven,
# dynamic task): the 100 models of configs/train_reacher.yaml under the base
# policy, the reflection y -> -y, the rotation to q0 = 0 (the paper's rotation)
# and to the target's azimuth, the group of reflection and rotation, and
# several fixed rotations at once. 100 episodes per policy per model, on the
# start distribution the models were trained on. Results: docs/results.md
# "Reacher". The same models on starts of any q0: configs/reacher_full_circle.yaml.
# Run: build/bin/symx run configs/reacher.yaml
env: {task: reacher, version: v5, start: gym, episodes: 100, seed: 1000}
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
output: ../results/reacher
