# Experiment 2's "Trained Random" models: 100 A2C models on a random base start
# (q1 ~ uniform(base_range)), 3M steps each. Run: symx train configs/train_random.yaml
task: widowx_reach
start: random_base
base_range: [-3.141592653589793, 3.141592653589793]
seeds: {first: 0, count: 100}
steps: 3000000
ensemble: 50
threads: 2
output: ../models/random
log: true
eval_episodes: 100
