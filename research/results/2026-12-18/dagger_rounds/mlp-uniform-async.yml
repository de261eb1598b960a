teacher: epg-async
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
  rollout_coverage: 0.4286880555555556
  loss: 0.04325760664652895
  accuracy: 0.9868773148148148
  switch_accuracy: 0.5000539665407447
  switch_share: 0.02144675925925926
  collect_s: 25.195312976837158
  total_s: 113.16769504547119
  eval: 0.31486000000000003
  kept: false
- round: 1
  beta: 0.5
  chunks: 17280
  rollout_coverage: 0.4142808333333333
  loss: 0.04196940106484625
  accuracy: 0.9879398148148149
  switch_accuracy: 0.5878898729303041
  switch_share: 0.024046296296296295
  collect_s: 21.79709792137146
  total_s: 133.39633655548096
  eval: 0.3948675
  kept: false
- round: 2
  beta: 0.25
  chunks: 25920
  rollout_coverage: 0.4201816666666667
  loss: 0.044450630905083666
  accuracy: 0.9874969135802469
  switch_accuracy: 0.5976195447901441
  switch_share: 0.02586651234567901
  collect_s: 22.441282987594604
  total_s: 192.43899583816528
  eval: 0.40188
  kept: false
- round: 3
  beta: 0.125
  chunks: 34560
  rollout_coverage: 0.41518611111111103
  loss: 0.05500944130950504
  accuracy: 0.9844554398148149
  switch_accuracy: 0.6253471176687075
  switch_share: 0.03459375
  collect_s: 23.22975444793701
  total_s: 271.7078893184662
  eval: 0.4121
  kept: true
- round: 4
  beta: 0.0
  chunks: 43200
  rollout_coverage: 0.39278527777777783
  loss: 0.07960051492231864
  accuracy: 0.975574074074074
  switch_accuracy: 0.6854447480733212
  switch_share: 0.060312962962962964
  collect_s: 25.577106714248657
  total_s: 311.462482213974
  eval: 0.3829675
  kept: false
dagger_wall_s: 1038.1
log:
- 'round 0: beta 1.000, rollout coverage 0.4287 (25.2 s)'
- '  epoch 0: loss 0.1123 accuracy 0.9765 switches 0.0214 of labels, accuracy 0.4091
  (18.1 s)'
- '  epoch 1: loss 0.0555 accuracy 0.9847 switches 0.0214 of labels, accuracy 0.4547
  (14.1 s)'
- '  epoch 2: loss 0.0501 accuracy 0.9857 switches 0.0214 of labels, accuracy 0.4723
  (14.0 s)'
- '  epoch 3: loss 0.0465 accuracy 0.9862 switches 0.0214 of labels, accuracy 0.4828
  (13.8 s)'
- '  epoch 4: loss 0.0444 accuracy 0.9867 switches 0.0214 of labels, accuracy 0.4970
  (13.9 s)'
- '  epoch 5: loss 0.0433 accuracy 0.9869 switches 0.0214 of labels, accuracy 0.5001
  (14.1 s)'
- 'round 0: eval 0.3149'
- 'round 1: beta 0.500, rollout coverage 0.4143 (21.8 s)'
- '  epoch 0: loss 0.0544 accuracy 0.9853 switches 0.0240 of labels, accuracy 0.5018
  (27.7 s)'
- '  epoch 1: loss 0.0486 accuracy 0.9866 switches 0.0240 of labels, accuracy 0.5484
  (27.3 s)'
- '  epoch 2: loss 0.0445 accuracy 0.9874 switches 0.0240 of labels, accuracy 0.5753
  (28.1 s)'
- '  epoch 3: loss 0.0420 accuracy 0.9879 switches 0.0240 of labels, accuracy 0.5879
  (27.7 s)'
- 'round 1: eval 0.3949'
- 'round 2: beta 0.250, rollout coverage 0.4202 (22.4 s)'
- '  epoch 0: loss 0.0553 accuracy 0.9855 switches 0.0259 of labels, accuracy 0.5419
  (41.6 s)'
- '  epoch 1: loss 0.0509 accuracy 0.9863 switches 0.0259 of labels, accuracy 0.5643
  (41.8 s)'
- '  epoch 2: loss 0.0471 accuracy 0.9870 switches 0.0259 of labels, accuracy 0.5826
  (42.8 s)'
- '  epoch 3: loss 0.0445 accuracy 0.9875 switches 0.0259 of labels, accuracy 0.5976
  (42.3 s)'
- 'round 2: eval 0.4019'
- 'round 3: beta 0.125, rollout coverage 0.4152 (23.2 s)'
- '  epoch 0: loss 0.0777 accuracy 0.9800 switches 0.0346 of labels, accuracy 0.5088
  (74.7 s)'
- '  epoch 1: loss 0.0663 accuracy 0.9823 switches 0.0346 of labels, accuracy 0.5729
  (57.7 s)'
- '  epoch 2: loss 0.0591 accuracy 0.9836 switches 0.0346 of labels, accuracy 0.6049
  (57.5 s)'
- '  epoch 3: loss 0.0550 accuracy 0.9845 switches 0.0346 of labels, accuracy 0.6253
  (55.1 s)'
- 'round 3: eval 0.4121'
- 'round 4: beta 0.000, rollout coverage 0.3928 (25.6 s)'
- '  epoch 0: loss 0.1287 accuracy 0.9642 switches 0.0603 of labels, accuracy 0.4937
  (71.0 s)'
- '  epoch 1: loss 0.0974 accuracy 0.9711 switches 0.0603 of labels, accuracy 0.6181
  (71.2 s)'
- '  epoch 2: loss 0.0859 accuracy 0.9739 switches 0.0603 of labels, accuracy 0.6615
  (69.7 s)'
- '  epoch 3: loss 0.0796 accuracy 0.9756 switches 0.0603 of labels, accuracy 0.6854
  (71.3 s)'
- 'round 4: eval 0.3830'
- kept round 3 (eval 0.4121)
