# Uses the out-of-tree plugin. plugin_path is where its build put
# libsymx_wrist_roll.so (relative to this file); SYMX_PLUGIN_PATH works too.
#   symx verify wrist_roll.yaml
#   symx run wrist_roll.yaml
env: {start: fixed, episodes: 20, seed: 0}
models: {example: model.pt}
plugin_path: [build]
plugins:
  - {name: wrist, library: wrist_roll, params: {index: 13}}
  - {name: reflect_y, preset: reflection}
policies:
  base: {candidates: []}
  wrist: {candidates: [wrist]}
  wrist_and_mirror: {candidates: [wrist, reflect_y, [wrist, reflect_y]]}
output: results
figures: false
