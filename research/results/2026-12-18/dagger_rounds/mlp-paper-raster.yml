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
  loss: 0.03003077829711967
  accuracy: 0.9908518518518519
  switch_accuracy: 0.6415579077176036
  switch_share: 0.022525462962962962
  collect_s: 20.848958253860474
  total_s: 100.58991646766663
  eval: 0.33971
  kept: false
- round: 1
  beta: 0.5
  chunks: 17280
  rollout_coverage: 0.4162208333333333
  loss: 0.034597314989125286
  accuracy: 0.9899270833333333
  switch_accuracy: 0.6250976181179226
  switch_share: 0.023712962962962963
  collect_s: 20.03947877883911
  total_s: 126.76377034187317
  eval: 0.36375749999999996
  kept: false
- round: 2
  beta: 0.25
  chunks: 25920
  rollout_coverage: 0.41499250000000004
  loss: 0.03929616245130698
  accuracy: 0.9890146604938271
  switch_accuracy: 0.6168243953732913
  switch_share: 0.02568287037037037
  collect_s: 26.45753264427185
  total_s: 251.718501329422
  eval: 0.4007625
  kept: true
- round: 3
  beta: 0.125
  chunks: 34560
  rollout_coverage: 0.4213194444444444
  loss: 0.04612559690519615
  accuracy: 0.9867390046296296
  switch_accuracy: 0.6036736878321036
  switch_share: 0.03027662037037037
  collect_s: 33.633371353149414
  total_s: 225.81415963172913
  eval: 0.39865249999999997
  kept: false
- round: 4
  beta: 0.0
  chunks: 43200
  rollout_coverage: 0.39602638888888886
  loss: 0.06228621410815804
  accuracy: 0.9796675925925926
  switch_accuracy: 0.69607867691871
  switch_share: 0.055454166666666665
  collect_s: 26.17331027984619
  total_s: 282.9109616279602
  eval: 0.39656250000000004
  kept: false
dagger_wall_s: 1004.1
log:
- 'round 0: beta 1.000, rollout coverage 0.4426 (20.8 s)'
- '  epoch 0: loss 0.1043 accuracy 0.9778 switches 0.0225 of labels, accuracy 0.4267
  (13.1 s)'
- '  epoch 1: loss 0.0409 accuracy 0.9880 switches 0.0225 of labels, accuracy 0.5574
  (13.5 s)'
- '  epoch 2: loss 0.0361 accuracy 0.9893 switches 0.0225 of labels, accuracy 0.5877
  (12.3 s)'
- '  epoch 3: loss 0.0329 accuracy 0.9902 switches 0.0225 of labels, accuracy 0.6172
  (14.7 s)'
- '  epoch 4: loss 0.0310 accuracy 0.9906 switches 0.0225 of labels, accuracy 0.6348
  (12.9 s)'
- '  epoch 5: loss 0.0300 accuracy 0.9909 switches 0.0225 of labels, accuracy 0.6416
  (13.2 s)'
- 'round 0: eval 0.3397'
- 'round 1: beta 0.500, rollout coverage 0.4162 (20.0 s)'
- '  epoch 0: loss 0.0458 accuracy 0.9877 switches 0.0237 of labels, accuracy 0.5454
  (24.6 s)'
- '  epoch 1: loss 0.0406 accuracy 0.9886 switches 0.0237 of labels, accuracy 0.5845
  (27.2 s)'
- '  epoch 2: loss 0.0368 accuracy 0.9894 switches 0.0237 of labels, accuracy 0.6107
  (27.5 s)'
- '  epoch 3: loss 0.0346 accuracy 0.9899 switches 0.0237 of labels, accuracy 0.6251
  (26.7 s)'
- 'round 1: eval 0.3638'
- 'round 2: beta 0.250, rollout coverage 0.4150 (26.5 s)'
- '  epoch 0: loss 0.0502 accuracy 0.9870 switches 0.0257 of labels, accuracy 0.5543
  (54.8 s)'
- '  epoch 1: loss 0.0457 accuracy 0.9878 switches 0.0257 of labels, accuracy 0.5798
  (56.1 s)'
- '  epoch 2: loss 0.0419 accuracy 0.9885 switches 0.0257 of labels, accuracy 0.6022
  (55.5 s)'
- '  epoch 3: loss 0.0393 accuracy 0.9890 switches 0.0257 of labels, accuracy 0.6168
  (56.7 s)'
- 'round 2: eval 0.4008'
- 'round 3: beta 0.125, rollout coverage 0.4213 (33.6 s)'
- '  epoch 0: loss 0.0639 accuracy 0.9837 switches 0.0303 of labels, accuracy 0.5155
  (48.9 s)'
- '  epoch 1: loss 0.0563 accuracy 0.9848 switches 0.0303 of labels, accuracy 0.5502
  (47.5 s)'
- '  epoch 2: loss 0.0500 accuracy 0.9859 switches 0.0303 of labels, accuracy 0.5818
  (46.4 s)'
- '  epoch 3: loss 0.0461 accuracy 0.9867 switches 0.0303 of labels, accuracy 0.6037
  (46.4 s)'
- 'round 3: eval 0.3987'
- 'round 4: beta 0.000, rollout coverage 0.3960 (26.2 s)'
- '  epoch 0: loss 0.1080 accuracy 0.9694 switches 0.0555 of labels, accuracy 0.5154
  (59.4 s)'
- '  epoch 1: loss 0.0781 accuracy 0.9758 switches 0.0555 of labels, accuracy 0.6409
  (60.2 s)'
- '  epoch 2: loss 0.0680 accuracy 0.9781 switches 0.0555 of labels, accuracy 0.6751
  (66.0 s)'
- '  epoch 3: loss 0.0623 accuracy 0.9797 switches 0.0555 of labels, accuracy 0.6961
  (68.8 s)'
- 'round 4: eval 0.3966'
- kept round 2 (eval 0.4008)
