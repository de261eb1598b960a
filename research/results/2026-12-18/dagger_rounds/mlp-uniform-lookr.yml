teacher: epg-lookahead-raster
settings:
  rounds: 4
  n_envs: 36
  chunk: 50
  burn_in: 10
  batch_chunks: 48
  epochs_first: 6
  epochs: 4
  learning_rate: 0.001
  beta_decay: 0.5
  sample: true
  switch_weight: 0.0
  refresh_states: true
  keep_best: true
  class_weight_power: 0.0
  batch_samples: 1024
  epoch_samples: 0
  seed: 1
  n_uavs: []
  memory: true
eval_seeds:
- 500
- 501
- 502
- 503
eval_n_uavs:
- 12
rounds:
- round: 0
  beta: 1.0
  chunks: 8640
  rollout_coverage: 0.48137277777777776
  loss: 0.04834400514320091
  accuracy: 0.9849861111111111
  switch_accuracy: 0.4717480602464628
  switch_share: 0.025358796296296296
  collect_s: 23.8647038936615
  total_s: 108.94674825668335
  eval: 0.31529
  kept: false
- round: 1
  beta: 0.5
  chunks: 17280
  rollout_coverage: 0.465526388888889
  loss: 0.08123873104210252
  accuracy: 0.9748414351851852
  switch_accuracy: 0.4305228043940875
  switch_share: 0.040247685185185185
  collect_s: 25.13752841949463
  total_s: 142.66352725028992
  eval: 0.4037975
  kept: true
- round: 2
  beta: 0.25
  chunks: 25920
  rollout_coverage: 0.4358022222222222
  loss: 0.13460735646147787
  accuracy: 0.9575949074074074
  switch_accuracy: 0.40987210231814547
  switch_share: 0.06563888888888889
  collect_s: 28.73146414756775
  total_s: 203.41761946678162
  eval: 0.3054225
  kept: false
- round: 3
  beta: 0.125
  chunks: 34560
  rollout_coverage: 0.27834583333333335
  loss: 0.2791380109168865
  accuracy: 0.9091099537037037
  switch_accuracy: 0.36447445475679224
  switch_share: 0.13044212962962962
  collect_s: 31.701081037521362
  total_s: 263.9575572013855
  eval: 0.19111
  kept: false
- round: 4
  beta: 0.0
  chunks: 43200
  rollout_coverage: 0.17422055555555555
  loss: 0.46393290509471186
  accuracy: 0.8437314814814815
  switch_accuracy: 0.35729555142592273
  switch_share: 0.21873425925925927
  collect_s: 33.74445033073425
  total_s: 341.193879365921
  eval: 0.1657375
  kept: false
dagger_wall_s: 1078.5
log:
- 'round 0: beta 1.000, rollout coverage 0.4814 (23.9 s)'
- '  epoch 0: loss 0.1192 accuracy 0.9743 switches 0.0254 of labels, accuracy 0.3453
  (14.0 s)'
- '  epoch 1: loss 0.0597 accuracy 0.9823 switches 0.0254 of labels, accuracy 0.4048
  (14.1 s)'
- '  epoch 2: loss 0.0543 accuracy 0.9836 switches 0.0254 of labels, accuracy 0.4336
  (14.0 s)'
- '  epoch 3: loss 0.0513 accuracy 0.9843 switches 0.0254 of labels, accuracy 0.4533
  (14.1 s)'
- '  epoch 4: loss 0.0494 accuracy 0.9848 switches 0.0254 of labels, accuracy 0.4640
  (14.4 s)'
- '  epoch 5: loss 0.0483 accuracy 0.9850 switches 0.0254 of labels, accuracy 0.4717
  (14.5 s)'
- 'round 0: eval 0.3153'
- 'round 1: beta 0.500, rollout coverage 0.4655 (25.1 s)'
- '  epoch 0: loss 0.0977 accuracy 0.9716 switches 0.0402 of labels, accuracy 0.3585
  (28.0 s)'
- '  epoch 1: loss 0.0902 accuracy 0.9730 switches 0.0402 of labels, accuracy 0.3925
  (32.0 s)'
- '  epoch 2: loss 0.0845 accuracy 0.9743 switches 0.0402 of labels, accuracy 0.4181
  (28.0 s)'
- '  epoch 3: loss 0.0812 accuracy 0.9748 switches 0.0402 of labels, accuracy 0.4305
  (28.8 s)'
- 'round 1: eval 0.4038'
- 'round 2: beta 0.250, rollout coverage 0.4358 (28.7 s)'
- '  epoch 0: loss 0.1576 accuracy 0.9535 switches 0.0656 of labels, accuracy 0.3491
  (43.9 s)'
- '  epoch 1: loss 0.1475 accuracy 0.9552 switches 0.0656 of labels, accuracy 0.3757
  (44.1 s)'
- '  epoch 2: loss 0.1395 accuracy 0.9566 switches 0.0656 of labels, accuracy 0.3962
  (43.1 s)'
- '  epoch 3: loss 0.1346 accuracy 0.9576 switches 0.0656 of labels, accuracy 0.4099
  (42.2 s)'
- 'round 2: eval 0.3054'
- 'round 3: beta 0.125, rollout coverage 0.2783 (31.7 s)'
- '  epoch 0: loss 0.3133 accuracy 0.9031 switches 0.1304 of labels, accuracy 0.3165
  (55.1 s)'
- '  epoch 1: loss 0.2979 accuracy 0.9055 switches 0.1304 of labels, accuracy 0.3373
  (57.1 s)'
- '  epoch 2: loss 0.2861 accuracy 0.9076 switches 0.1304 of labels, accuracy 0.3535
  (59.1 s)'
- '  epoch 3: loss 0.2791 accuracy 0.9091 switches 0.1304 of labels, accuracy 0.3645
  (59.2 s)'
- 'round 3: eval 0.1911'
- 'round 4: beta 0.000, rollout coverage 0.1742 (33.7 s)'
- '  epoch 0: loss 0.5125 accuracy 0.8330 switches 0.2187 of labels, accuracy 0.3041
  (75.3 s)'
- '  epoch 1: loss 0.4890 accuracy 0.8376 switches 0.2187 of labels, accuracy 0.3294
  (75.0 s)'
- '  epoch 2: loss 0.4732 accuracy 0.8414 switches 0.2187 of labels, accuracy 0.3478
  (79.0 s)'
- '  epoch 3: loss 0.4639 accuracy 0.8437 switches 0.2187 of labels, accuracy 0.3573
  (75.4 s)'
- 'round 4: eval 0.1657'
- kept round 1 (eval 0.4038)
