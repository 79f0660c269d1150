env: {}
models: {a: models/a.pt}
policies: {base: {candidates: []}}
output: o
---
env: {}
