# The reacher's models (issue 13): 100 A2C models on Gymnasium Reacher-v5's
# start distribution, 1M steps each (SB3 A2C defaults, as for WidowX), a budget
# at which A2C partly solves the task (published A2C at 1M steps: -6.7 +- 2.3,
# tianshou; docs/tasks.md). Run: symx train configs/train_reacher.yaml
task: reacher
version: v5
start: gym
seeds: {first: 0, count: 100}
steps: 1000000
ensemble: 50        # models trained together in one batched ensemble
threads: 2          # ensembles trained side by side
output: ../models/reacher
log: true           # a training log CSV per model
eval_episodes: 100  # deterministic evaluation for the JSON sidecar
