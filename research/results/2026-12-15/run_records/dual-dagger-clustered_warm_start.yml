teacher: epg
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
  epoch_samples: 432000
  seed: 1
eval_seeds:
- 500
- 501
- 502
- 503
rounds:
- round: 0
  beta: 1.0
  chunks: 8640
  rollout_coverage: 0.22810172366097892
  loss: 0.026616678912089103
  accuracy: 0.9929571759259259
  switch_accuracy: 0.5140442455878698
  switch_share: 0.011640625
  collect_s: 115.3244321346283
  total_s: 1058.3507421016693
  eval: 0.052234049890277016
  kept: false
- round: 1
  beta: 0.5
  chunks: 17280
  rollout_coverage: 0.2045276967452504
  loss: 0.046336862320701284
  accuracy: 0.9875260416666667
  switch_accuracy: 0.4099936948297604
  switch_share: 0.01835648148148148
  collect_s: 58.637038707733154
  total_s: 653.565114736557
  eval: 0.054733008203615166
  kept: false
- round: 2
  beta: 0.25
  chunks: 25920
  rollout_coverage: 0.13356944493338566
  loss: 0.0817155978952845
  accuracy: 0.9750028935185185
  switch_accuracy: 0.48559427708866576
  switch_share: 0.04408854166666667
  collect_s: 58.075958490371704
  total_s: 920.1918041706085
  eval: 0.061527559038615134
  kept: true
- round: 3
  beta: 0.125
  chunks: 34560
  rollout_coverage: 0.10435800400182879
  loss: 0.13257187410361237
  accuracy: 0.962271412037037
  switch_accuracy: 0.558341743653443
  switch_share: 0.07454282407407407
  collect_s: 51.15230965614319
  total_s: 707.1809828281403
  eval: 0.05113395961447491
  kept: false
- round: 4
  beta: 0.0
  chunks: 43200
  rollout_coverage: 0.04886819648022221
  loss: 0.17754086423665286
  accuracy: 0.9509924768518518
  switch_accuracy: 0.48135229407029784
  switch_share: 0.08627314814814815
  collect_s: 44.54199457168579
  total_s: 562.798182964325
  eval: 0.05094421831520845
  kept: false
dagger_wall_s: 3942.6
log:
- 'round 0: beta 1.000, rollout coverage 0.2281 (115.3 s)'
- '  epoch 0: loss 0.2942 accuracy 0.8927 switches 0.0116 of labels, accuracy 0.4807
  (172.2 s)'
- '  epoch 1: loss 0.0374 accuracy 0.9920 switches 0.0116 of labels, accuracy 0.4693
  (172.3 s)'
- '  epoch 2: loss 0.0314 accuracy 0.9925 switches 0.0116 of labels, accuracy 0.4872
  (178.0 s)'
- '  epoch 3: loss 0.0288 accuracy 0.9927 switches 0.0116 of labels, accuracy 0.4999
  (150.8 s)'
- '  epoch 4: loss 0.0273 accuracy 0.9929 switches 0.0116 of labels, accuracy 0.5076
  (83.2 s)'
- '  epoch 5: loss 0.0266 accuracy 0.9930 switches 0.0116 of labels, accuracy 0.5140
  (122.2 s)'
- 'round 0: eval 0.0522'
- 'round 1: beta 0.500, rollout coverage 0.2045 (58.6 s)'
- '  epoch 0: loss 0.0542 accuracy 0.9866 switches 0.0177 of labels, accuracy 0.3760
  (120.4 s)'
- '  epoch 1: loss 0.0493 accuracy 0.9872 switches 0.0178 of labels, accuracy 0.3819
  (118.8 s)'
- '  epoch 2: loss 0.0489 accuracy 0.9871 switches 0.0188 of labels, accuracy 0.4046
  (119.7 s)'
- '  epoch 3: loss 0.0463 accuracy 0.9875 switches 0.0184 of labels, accuracy 0.4100
  (119.4 s)'
- 'round 1: eval 0.0547'
- 'round 2: beta 0.250, rollout coverage 0.1336 (58.1 s)'
- '  epoch 0: loss 0.1046 accuracy 0.9695 switches 0.0425 of labels, accuracy 0.3835
  (201.7 s)'
- '  epoch 1: loss 0.0918 accuracy 0.9730 switches 0.0431 of labels, accuracy 0.4463
  (127.5 s)'
- '  epoch 2: loss 0.0832 accuracy 0.9748 switches 0.0426 of labels, accuracy 0.4689
  (128.5 s)'
- '  epoch 3: loss 0.0817 accuracy 0.9750 switches 0.0441 of labels, accuracy 0.4856
  (163.4 s)'
- 'round 2: eval 0.0615'
- 'round 3: beta 0.125, rollout coverage 0.1044 (51.2 s)'
- '  epoch 0: loss 0.1864 accuracy 0.9470 switches 0.0755 of labels, accuracy 0.4079
  (103.5 s)'
- '  epoch 1: loss 0.1554 accuracy 0.9563 switches 0.0778 of labels, accuracy 0.5261
  (96.5 s)'
- '  epoch 2: loss 0.1375 accuracy 0.9606 switches 0.0775 of labels, accuracy 0.5656
  (113.1 s)'
- '  epoch 3: loss 0.1326 accuracy 0.9623 switches 0.0745 of labels, accuracy 0.5583
  (95.7 s)'
- 'round 3: eval 0.0511'
- 'round 4: beta 0.000, rollout coverage 0.0489 (44.5 s)'
- '  epoch 0: loss 0.1982 accuracy 0.9467 switches 0.0870 of labels, accuracy 0.4507
  (69.5 s)'
- '  epoch 1: loss 0.1863 accuracy 0.9499 switches 0.0868 of labels, accuracy 0.4846
  (89.9 s)'
- '  epoch 2: loss 0.1829 accuracy 0.9495 switches 0.0856 of labels, accuracy 0.4660
  (88.9 s)'
- '  epoch 3: loss 0.1775 accuracy 0.9510 switches 0.0863 of labels, accuracy 0.4814
  (78.7 s)'
- 'round 4: eval 0.0509'
- kept round 2 (eval 0.0615)
