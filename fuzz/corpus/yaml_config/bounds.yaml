env: {episodes: 2000000000}
models: {a: models/a.pt}
policies: {base: {candidates: []}}
output: ""
threads: 100000
