# The exact symmetries of the WidowX reach task that symx ships, for
# `symx verify configs/symmetries.yaml` (and `symx plugins`). The fixed-angle
# rotations of configs/experiment1.yaml are left out: they are exact except at the
# +-pi seam where q1 is wrapped, which `symx verify configs/experiment1.yaml` shows.
plugins:
  - {name: reflect_y, preset: reflection}
  - {name: full_mirror, library: reflection, params: {obs_negate: [1, 4, 7, 9, 13], action_negate: [0, 4]}}
  - {name: rotate_base, preset: rotation}
  - name: reflect_y_as_data
    library: permutation
    params: {obs_signs: [1, -1, 1, 1, -1, 1, 1, -1, 1, -1, 1, 1, 1, 1, 1], action_signs: [-1, 1, 1, 1, 1, 1]}
policies:
  group: {candidates: [[rotate_base, reflect_y], [reflect_y, rotate_base]]}
