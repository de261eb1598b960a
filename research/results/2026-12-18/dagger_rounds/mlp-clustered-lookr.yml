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
  rollout_coverage: 0.28637481999088354
  loss: 0.05598100871178839
  accuracy: 0.9843101851851852
  switch_accuracy: 0.45232403718459496
  switch_share: 0.026145833333333333
  collect_s: 23.486328840255737
  total_s: 110.11256814002991
  eval: 0.19369971006446685
  kept: false
- round: 1
  beta: 0.5
  chunks: 17280
  rollout_coverage: 0.29509106774961086
  loss: 0.08876288877593147
  accuracy: 0.9744375
  switch_accuracy: 0.4226076689531092
  switch_share: 0.041171296296296296
  collect_s: 29.80397891998291
  total_s: 148.8981511592865
  eval: 0.22065703331480152
  kept: false
- round: 2
  beta: 0.25
  chunks: 25920
  rollout_coverage: 0.2838446796409688
  loss: 0.12798265136024098
  accuracy: 0.9628996913580247
  switch_accuracy: 0.38456906697320525
  switch_share: 0.05638425925925926
  collect_s: 25.690080881118774
  total_s: 199.90375423431396
  eval: 0.2239822453954642
  kept: true
- round: 3
  beta: 0.125
  chunks: 34560
  rollout_coverage: 0.24045590461186547
  loss: 0.19087961415449778
  accuracy: 0.942640625
  switch_accuracy: 0.3492619499653218
  switch_share: 0.08260474537037037
  collect_s: 28.81068205833435
  total_s: 265.3499004840851
  eval: 0.20336084466051776
  kept: false
- round: 4
  beta: 0.0
  chunks: 43200
  rollout_coverage: 0.18454694251749196
  loss: 0.29039886474079557
  accuracy: 0.9055675925925926
  switch_accuracy: 0.3879574993693053
  switch_share: 0.14130509259259258
  collect_s: 33.01560378074646
  total_s: 335.82265853881836
  eval: 0.15045479325743455
  kept: false
dagger_wall_s: 1077.7
log:
- 'round 0: beta 1.000, rollout coverage 0.2864 (23.5 s)'
- '  epoch 0: loss 0.1343 accuracy 0.9693 switches 0.0261 of labels, accuracy 0.3579
  (14.1 s)'
- '  epoch 1: loss 0.0665 accuracy 0.9821 switches 0.0261 of labels, accuracy 0.3928
  (14.0 s)'
- '  epoch 2: loss 0.0621 accuracy 0.9828 switches 0.0261 of labels, accuracy 0.4108
  (14.1 s)'
- '  epoch 3: loss 0.0592 accuracy 0.9835 switches 0.0261 of labels, accuracy 0.4308
  (14.0 s)'
- '  epoch 4: loss 0.0571 accuracy 0.9840 switches 0.0261 of labels, accuracy 0.4467
  (15.2 s)'
- '  epoch 5: loss 0.0560 accuracy 0.9843 switches 0.0261 of labels, accuracy 0.4523
  (14.8 s)'
- 'round 0: eval 0.1937'
- 'round 1: beta 0.500, rollout coverage 0.2951 (29.8 s)'
- '  epoch 0: loss 0.1059 accuracy 0.9715 switches 0.0412 of labels, accuracy 0.3603
  (29.1 s)'
- '  epoch 1: loss 0.0976 accuracy 0.9730 switches 0.0412 of labels, accuracy 0.3936
  (31.4 s)'
- '  epoch 2: loss 0.0919 accuracy 0.9739 switches 0.0412 of labels, accuracy 0.4125
  (28.2 s)'
- '  epoch 3: loss 0.0888 accuracy 0.9744 switches 0.0412 of labels, accuracy 0.4226
  (29.6 s)'
- 'round 1: eval 0.2207'
- 'round 2: beta 0.250, rollout coverage 0.2838 (25.7 s)'
- '  epoch 0: loss 0.1464 accuracy 0.9607 switches 0.0564 of labels, accuracy 0.3471
  (43.6 s)'
- '  epoch 1: loss 0.1385 accuracy 0.9615 switches 0.0564 of labels, accuracy 0.3613
  (44.9 s)'
- '  epoch 2: loss 0.1320 accuracy 0.9624 switches 0.0564 of labels, accuracy 0.3771
  (42.3 s)'
- '  epoch 3: loss 0.1280 accuracy 0.9629 switches 0.0564 of labels, accuracy 0.3846
  (42.0 s)'
- 'round 2: eval 0.2240'
- 'round 3: beta 0.125, rollout coverage 0.2405 (28.8 s)'
- '  epoch 0: loss 0.2217 accuracy 0.9395 switches 0.0826 of labels, accuracy 0.3100
  (56.7 s)'
- '  epoch 1: loss 0.2077 accuracy 0.9406 switches 0.0826 of labels, accuracy 0.3245
  (58.5 s)'
- '  epoch 2: loss 0.1972 accuracy 0.9417 switches 0.0826 of labels, accuracy 0.3383
  (59.8 s)'
- '  epoch 3: loss 0.1909 accuracy 0.9426 switches 0.0826 of labels, accuracy 0.3493
  (59.2 s)'
- 'round 3: eval 0.2034'
- 'round 4: beta 0.000, rollout coverage 0.1845 (33.0 s)'
- '  epoch 0: loss 0.3559 accuracy 0.8935 switches 0.1413 of labels, accuracy 0.2967
  (73.9 s)'
- '  epoch 1: loss 0.3174 accuracy 0.8998 switches 0.1413 of labels, accuracy 0.3497
  (76.4 s)'
- '  epoch 2: loss 0.2999 accuracy 0.9033 switches 0.1413 of labels, accuracy 0.3746
  (76.4 s)'
- '  epoch 3: loss 0.2904 accuracy 0.9056 switches 0.1413 of labels, accuracy 0.3880
  (73.4 s)'
- 'round 4: eval 0.1505'
- kept round 2 (eval 0.2240)
