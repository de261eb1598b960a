teacher: epg-raster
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
  rollout_coverage: 0.4425861111111111
  loss: 0.028740041675115072
  accuracy: 0.9913611111111111
  switch_accuracy: 0.6585140273353202
  switch_share: 0.022525462962962962
  collect_s: 23.135586261749268
  total_s: 118.79169058799744
  eval: 0.320765
  kept: false
- round: 1
  beta: 0.5
  chunks: 17280
  rollout_coverage: 0.4105519444444444
  loss: 0.033056977310666334
  accuracy: 0.9900983796296297
  switch_accuracy: 0.6229127556565557
  switch_share: 0.02342824074074074
  collect_s: 23.892805576324463
  total_s: 149.35056328773499
  eval: 0.36568500000000004
  kept: false
- round: 2
  beta: 0.25
  chunks: 25920
  rollout_coverage: 0.41752194444444446
  loss: 0.03722097032636772
  accuracy: 0.9890200617283951
  switch_accuracy: 0.6299537696624313
  switch_share: 0.02653780864197531
  collect_s: 23.133196353912354
  total_s: 260.05932569503784
  eval: 0.38083999999999996
  kept: false
- round: 3
  beta: 0.125
  chunks: 34560
  rollout_coverage: 0.42037361111111105
  loss: 0.04141474785738521
  accuracy: 0.9875196759259259
  switch_accuracy: 0.6707215924799558
  switch_share: 0.03349074074074074
  collect_s: 36.21353244781494
  total_s: 301.1547996997833
  eval: 0.3949975
  kept: true
- round: 4
  beta: 0.0
  chunks: 43200
  rollout_coverage: 0.38586805555555553
  loss: 0.06009305320050981
  accuracy: 0.9796694444444445
  switch_accuracy: 0.7294853029035727
  switch_share: 0.06199259259259259
  collect_s: 27.0213143825531
  total_s: 339.96124625205994
  eval: 0.385265
  kept: false
dagger_wall_s: 1186.4
log:
- 'round 0: beta 1.000, rollout coverage 0.4426 (23.1 s)'
- '  epoch 0: loss 0.1075 accuracy 0.9763 switches 0.0225 of labels, accuracy 0.4213
  (16.3 s)'
- '  epoch 1: loss 0.0405 accuracy 0.9881 switches 0.0225 of labels, accuracy 0.5590
  (16.5 s)'
- '  epoch 2: loss 0.0352 accuracy 0.9896 switches 0.0225 of labels, accuracy 0.5963
  (15.0 s)'
- '  epoch 3: loss 0.0318 accuracy 0.9905 switches 0.0225 of labels, accuracy 0.6256
  (16.5 s)'
- '  epoch 4: loss 0.0298 accuracy 0.9911 switches 0.0225 of labels, accuracy 0.6466
  (15.9 s)'
- '  epoch 5: loss 0.0287 accuracy 0.9914 switches 0.0225 of labels, accuracy 0.6585
  (15.5 s)'
- 'round 0: eval 0.3208'
- 'round 1: beta 0.500, rollout coverage 0.4106 (23.9 s)'
- '  epoch 0: loss 0.0455 accuracy 0.9878 switches 0.0234 of labels, accuracy 0.5446
  (31.6 s)'
- '  epoch 1: loss 0.0397 accuracy 0.9889 switches 0.0234 of labels, accuracy 0.5850
  (31.7 s)'
- '  epoch 2: loss 0.0357 accuracy 0.9896 switches 0.0234 of labels, accuracy 0.6062
  (31.0 s)'
- '  epoch 3: loss 0.0331 accuracy 0.9901 switches 0.0234 of labels, accuracy 0.6229
  (30.3 s)'
- 'round 1: eval 0.3657'
- 'round 2: beta 0.250, rollout coverage 0.4175 (23.1 s)'
- '  epoch 0: loss 0.0523 accuracy 0.9863 switches 0.0265 of labels, accuracy 0.5421
  (50.3 s)'
- '  epoch 1: loss 0.0462 accuracy 0.9872 switches 0.0265 of labels, accuracy 0.5712
  (51.7 s)'
- '  epoch 2: loss 0.0407 accuracy 0.9882 switches 0.0265 of labels, accuracy 0.6037
  (67.2 s)'
- '  epoch 3: loss 0.0372 accuracy 0.9890 switches 0.0265 of labels, accuracy 0.6300
  (65.8 s)'
- 'round 2: eval 0.3808'
- 'round 3: beta 0.125, rollout coverage 0.4204 (36.2 s)'
- '  epoch 0: loss 0.0671 accuracy 0.9822 switches 0.0335 of labels, accuracy 0.5214
  (95.1 s)'
- '  epoch 1: loss 0.0544 accuracy 0.9843 switches 0.0335 of labels, accuracy 0.5856
  (56.1 s)'
- '  epoch 2: loss 0.0462 accuracy 0.9862 switches 0.0335 of labels, accuracy 0.6367
  (55.9 s)'
- '  epoch 3: loss 0.0414 accuracy 0.9875 switches 0.0335 of labels, accuracy 0.6707
  (55.0 s)'
- 'round 3: eval 0.3950'
- 'round 4: beta 0.000, rollout coverage 0.3859 (27.0 s)'
- '  epoch 0: loss 0.1065 accuracy 0.9679 switches 0.0620 of labels, accuracy 0.5592
  (71.6 s)'
- '  epoch 1: loss 0.0781 accuracy 0.9743 switches 0.0620 of labels, accuracy 0.6622
  (70.9 s)'
- '  epoch 2: loss 0.0667 accuracy 0.9775 switches 0.0620 of labels, accuracy 0.7044
  (80.0 s)'
- '  epoch 3: loss 0.0601 accuracy 0.9797 switches 0.0620 of labels, accuracy 0.7295
  (86.8 s)'
- 'round 4: eval 0.3853'
- kept round 3 (eval 0.3950)
