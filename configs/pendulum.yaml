# Pendulum: RL Zoo's own models (DLR-RM/rl-trained-agents, MIT, see
# tests/data/sb3/ATTRIBUTION.md), imported with `symx import sb3` by
# scripts/import_rl_zoo.sh into models/pendulum/, on the pendulum task
# (Gymnasium Pendulum-v1 in MuJoCo). 750 episodes of 200 steps per policy, as
# RL Zoo's benchmark (150000 steps), deterministic actions. A2C has a critic V
# (choose: value); SAC has none, only Q (choose: q scores each view by
# Q(g.o, pi(g.o))). Results: docs/results.md "Pendulum: RL Zoo's own models".
# Run: build/bin/symx run configs/pendulum.yaml
env: {task: pendulum, episodes: 750, seed: 0}
models:
  a2c: ../models/pendulum/rl_zoo_a2c.pt
  sac: ../models/pendulum/rl_zoo_sac.pt
plugins:
  - {name: reflect, preset: reflection}    # theta -> -theta: obs 1 2, action 0 negated
policies:
  base: {candidates: []}
  reflection_value: {candidates: [reflect], choose: value, models: [a2c]}
  reflection_q: {candidates: [reflect], choose: q, models: [sac]}
baseline: base
output: ../results/pendulum
