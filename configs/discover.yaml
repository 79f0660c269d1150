# symx discover configs/discover.yaml (docs/discover.md): the signed
# permutations of widowx_reach's observation and action that verify accepts,
# and the paper's rotation about the base axis (obs 0-2, 3-5, 6-8 are xyz
# vectors, obs 9 is q1) by -q1 and by fixed angles.
env: {task: widowx_reach, episodes: 100, seed: 0}
verify: {states: 2000, clip_states: 500}
discover:
  prefilter_states: 16
  rotations:
    - {vectors: [0, 3, 6], angle_index: 9, angles_deg: [90, 180, 270]}
