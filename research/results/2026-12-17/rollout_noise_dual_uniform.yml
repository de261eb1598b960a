slots_probed_to: 950
command: python scripts/research/rollout_noise.py --base policies/dual_exit-paper-uniform-U12-k1.zip
  --preset paper-uniform --seeds 760 --every 50 --out results/research/rollout_noise_dual_uniform.yml
base: policies/dual_exit-paper-uniform-U12-k1.zip
preset: paper-uniform
seeds: '760'
battery_value: 12.446594243121085
repeats: 8
every: 50
candidates: 67
score_sd_one_rollout: 105.15522206458611
spread_of_candidate_means: 28.318902318079473
advantage_sd_one_rollout: 52.374100269039594
advantage_of_the_mean_abs: 22.331952954283434
retest_agreement:
  1: 0.6239316239316239
  2: 0.3888888888888889
  4: 0.5256410256410257
