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
  rollout_coverage: 0.42752305555555553
  loss: 0.03940911072875476
  accuracy: 0.9881568287037037
  switch_accuracy: 0.3990783410138249
  switch_share: 0.01569733796296296
  collect_s: 114.98797178268433
  total_s: 1058.016869544983
  eval: 0.1831725
  kept: true
- round: 1
  beta: 0.5
  chunks: 17280
  rollout_coverage: 0.37295444444444453
  loss: 0.05479996566039821
  accuracy: 0.9837094907407408
  switch_accuracy: 0.3854005167958656
  switch_share: 0.022395833333333334
  collect_s: 58.66914439201355
  total_s: 656.2996833324432
  eval: 0.141945
  kept: false
- round: 2
  beta: 0.25
  chunks: 25920
  rollout_coverage: 0.2646816666666667
  loss: 0.09509256107525693
  accuracy: 0.9727777777777777
  switch_accuracy: 0.39972507596585155
  switch_share: 0.03999421296296296
  collect_s: 57.36055946350098
  total_s: 899.1421601772308
  eval: 0.11914000000000001
  kept: false
- round: 3
  beta: 0.125
  chunks: 34560
  rollout_coverage: 0.16021555555555558
  loss: 0.13460487161452572
  accuracy: 0.9569994212962963
  switch_accuracy: 0.4262806987931471
  switch_share: 0.06857060185185185
  collect_s: 53.696927309036255
  total_s: 698.9385659694672
  eval: 0.1278575
  kept: false
- round: 4
  beta: 0.0
  chunks: 43200
  rollout_coverage: 0.1232211111111111
  loss: 0.28316493241323365
  accuracy: 0.913214699074074
  switch_accuracy: 0.39358168761220824
  switch_share: 0.12893518518518518
  collect_s: 43.316001176834106
  total_s: 570.1478867530823
  eval: 0.0987875
  kept: false
dagger_wall_s: 3923.0
log:
- 'round 0: beta 1.000, rollout coverage 0.4275 (115.0 s)'
- '  epoch 0: loss 0.2044 accuracy 0.9473 switches 0.0157 of labels, accuracy 0.3613
  (173.3 s)'
- '  epoch 1: loss 0.0497 accuracy 0.9866 switches 0.0157 of labels, accuracy 0.3825
  (177.6 s)'
- '  epoch 2: loss 0.0437 accuracy 0.9877 switches 0.0157 of labels, accuracy 0.3928
  (180.6 s)'
- '  epoch 3: loss 0.0413 accuracy 0.9879 switches 0.0157 of labels, accuracy 0.3937
  (148.7 s)'
- '  epoch 4: loss 0.0401 accuracy 0.9880 switches 0.0157 of labels, accuracy 0.3961
  (80.8 s)'
- '  epoch 5: loss 0.0394 accuracy 0.9882 switches 0.0157 of labels, accuracy 0.3991
  (122.9 s)'
- 'round 0: eval 0.1832'
- 'round 1: beta 0.500, rollout coverage 0.3730 (58.7 s)'
- '  epoch 0: loss 0.0633 accuracy 0.9828 switches 0.0220 of labels, accuracy 0.3463
  (119.9 s)'
- '  epoch 1: loss 0.0578 accuracy 0.9835 switches 0.0219 of labels, accuracy 0.3628
  (118.6 s)'
- '  epoch 2: loss 0.0556 accuracy 0.9835 switches 0.0226 of labels, accuracy 0.3895
  (120.6 s)'
- '  epoch 3: loss 0.0548 accuracy 0.9837 switches 0.0224 of labels, accuracy 0.3854
  (120.9 s)'
- 'round 1: eval 0.1419'
- 'round 2: beta 0.250, rollout coverage 0.2647 (57.4 s)'
- '  epoch 0: loss 0.1107 accuracy 0.9702 switches 0.0389 of labels, accuracy 0.3483
  (201.2 s)'
- '  epoch 1: loss 0.1062 accuracy 0.9708 switches 0.0401 of labels, accuracy 0.3597
  (125.4 s)'
- '  epoch 2: loss 0.0968 accuracy 0.9725 switches 0.0399 of labels, accuracy 0.3931
  (112.4 s)'
- '  epoch 3: loss 0.0951 accuracy 0.9728 switches 0.0400 of labels, accuracy 0.3997
  (171.6 s)'
- 'round 2: eval 0.1191'
- 'round 3: beta 0.125, rollout coverage 0.1602 (53.7 s)'
- '  epoch 0: loss 0.1522 accuracy 0.9533 switches 0.0687 of labels, accuracy 0.3876
  (102.9 s)'
- '  epoch 1: loss 0.1435 accuracy 0.9550 switches 0.0690 of labels, accuracy 0.4118
  (83.9 s)'
- '  epoch 2: loss 0.1365 accuracy 0.9571 switches 0.0686 of labels, accuracy 0.4340
  (105.7 s)'
- '  epoch 3: loss 0.1346 accuracy 0.9570 switches 0.0686 of labels, accuracy 0.4263
  (106.6 s)'
- 'round 3: eval 0.1279'
- 'round 4: beta 0.000, rollout coverage 0.1232 (43.3 s)'
- '  epoch 0: loss 0.3424 accuracy 0.9011 switches 0.1300 of labels, accuracy 0.3038
  (72.9 s)'
- '  epoch 1: loss 0.3008 accuracy 0.9081 switches 0.1267 of labels, accuracy 0.3393
  (79.4 s)'
- '  epoch 2: loss 0.3004 accuracy 0.9085 switches 0.1308 of labels, accuracy 0.3750
  (87.2 s)'
- '  epoch 3: loss 0.2832 accuracy 0.9132 switches 0.1289 of labels, accuracy 0.3936
  (85.1 s)'
- 'round 4: eval 0.0988'
- kept round 0 (eval 0.1832)
