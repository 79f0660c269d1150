# Experiment 1's base models: 100 A2C models on the fixed start, 3M steps each
# (SB3 A2C defaults, see docs/models.md). Run: symx train configs/train_exp1.yaml
task: widowx_reach
start: fixed
seeds: {first: 0, count: 100}
steps: 3000000
ensemble: 50        # models trained together in one batched ensemble
threads: 2          # ensembles trained side by side
output: ../models/exp1
log: true           # a training log CSV per model
eval_episodes: 100  # deterministic evaluation for the JSON sidecar
