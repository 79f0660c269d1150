env: {start: random_base, base_range: [-1.5, 1.5], episodes: 10, seed: 4, batch: 3}
models:
  exp1: models/*.pt
  b: [models/a.pt, models/b.pt]
plugins:
  - {name: reflect_y, library: reflection, params: {obs_negate: [1, 4, 7, 9], action_negate: [0]}}
  - {name: rotate_base, preset: rotation}
policies:
  base: {candidates: []}
  combined: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]], choose: average, models: [exp1]}
baseline: base
output: out
threads: 3
figures: false
