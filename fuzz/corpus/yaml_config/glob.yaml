env: {}
models: {a: "models/[ab].pt"}
policies: {p: {candidates: [r]}}
plugins: [{name: r, library: x}]
output: o
