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
  rollout_coverage: 0.23241939343925944
  loss: 0.03168909186787076
  accuracy: 0.9912986111111111
  switch_accuracy: 0.5685803167420814
  switch_share: 0.016370370370370372
  collect_s: 24.57628107070923
  total_s: 111.57493042945862
  eval: 0.16373776773922996
  kept: false
- round: 1
  beta: 0.5
  chunks: 17280
  rollout_coverage: 0.2351022839868499
  loss: 0.036067065204735155
  accuracy: 0.9902881944444445
  switch_accuracy: 0.601639344262295
  switch_share: 0.020474537037037038
  collect_s: 21.087170839309692
  total_s: 132.77300643920898
  eval: 0.2217909495861465
  kept: false
- round: 2
  beta: 0.25
  chunks: 25920
  rollout_coverage: 0.2428421513054162
  loss: 0.041586578015192055
  accuracy: 0.9889845679012346
  switch_accuracy: 0.5920951264444817
  switch_share: 0.023036265432098767
  collect_s: 21.93094563484192
  total_s: 194.44812321662903
  eval: 0.23591104433366625
  kept: true
- round: 3
  beta: 0.125
  chunks: 34560
  rollout_coverage: 0.2330642459979468
  loss: 0.05218763344872881
  accuracy: 0.9854438657407407
  switch_accuracy: 0.5693235501055383
  switch_share: 0.028787615740740742
  collect_s: 22.61228919029236
  total_s: 268.7956144809723
  eval: 0.23205908449880994
  kept: false
- round: 4
  beta: 0.0
  chunks: 43200
  rollout_coverage: 0.22083527060717853
  loss: 0.07255201390981675
  accuracy: 0.9767842592592593
  switch_accuracy: 0.6689044084075959
  switch_share: 0.05475648148148148
  collect_s: 24.10547971725464
  total_s: 308.1044030189514
  eval: 0.2130677873531694
  kept: false
dagger_wall_s: 1031.3
log:
- 'round 0: beta 1.000, rollout coverage 0.2324 (24.6 s)'
- '  epoch 0: loss 0.1111 accuracy 0.9726 switches 0.0164 of labels, accuracy 0.4610
  (17.8 s)'
- '  epoch 1: loss 0.0413 accuracy 0.9896 switches 0.0164 of labels, accuracy 0.4986
  (13.6 s)'
- '  epoch 2: loss 0.0376 accuracy 0.9903 switches 0.0164 of labels, accuracy 0.5238
  (13.8 s)'
- '  epoch 3: loss 0.0345 accuracy 0.9908 switches 0.0164 of labels, accuracy 0.5516
  (13.7 s)'
- '  epoch 4: loss 0.0326 accuracy 0.9911 switches 0.0164 of labels, accuracy 0.5633
  (14.0 s)'
- '  epoch 5: loss 0.0317 accuracy 0.9913 switches 0.0164 of labels, accuracy 0.5686
  (13.8 s)'
- 'round 0: eval 0.1637'
- 'round 1: beta 0.500, rollout coverage 0.2351 (21.1 s)'
- '  epoch 0: loss 0.0487 accuracy 0.9878 switches 0.0205 of labels, accuracy 0.5007
  (27.7 s)'
- '  epoch 1: loss 0.0424 accuracy 0.9892 switches 0.0205 of labels, accuracy 0.5581
  (27.7 s)'
- '  epoch 2: loss 0.0383 accuracy 0.9898 switches 0.0205 of labels, accuracy 0.5842
  (28.1 s)'
- '  epoch 3: loss 0.0361 accuracy 0.9903 switches 0.0205 of labels, accuracy 0.6016
  (27.4 s)'
- 'round 1: eval 0.2218'
- 'round 2: beta 0.250, rollout coverage 0.2428 (21.9 s)'
- '  epoch 0: loss 0.0529 accuracy 0.9871 switches 0.0230 of labels, accuracy 0.5296
  (44.0 s)'
- '  epoch 1: loss 0.0481 accuracy 0.9879 switches 0.0230 of labels, accuracy 0.5562
  (42.0 s)'
- '  epoch 2: loss 0.0441 accuracy 0.9885 switches 0.0230 of labels, accuracy 0.5788
  (42.7 s)'
- '  epoch 3: loss 0.0416 accuracy 0.9890 switches 0.0230 of labels, accuracy 0.5921
  (42.4 s)'
- 'round 2: eval 0.2359'
- 'round 3: beta 0.125, rollout coverage 0.2331 (22.6 s)'
- '  epoch 0: loss 0.0698 accuracy 0.9828 switches 0.0288 of labels, accuracy 0.4854
  (74.5 s)'
- '  epoch 1: loss 0.0620 accuracy 0.9837 switches 0.0288 of labels, accuracy 0.5192
  (58.0 s)'
- '  epoch 2: loss 0.0559 accuracy 0.9847 switches 0.0288 of labels, accuracy 0.5473
  (57.2 s)'
- '  epoch 3: loss 0.0522 accuracy 0.9854 switches 0.0288 of labels, accuracy 0.5693
  (54.5 s)'
- 'round 3: eval 0.2321'
- 'round 4: beta 0.000, rollout coverage 0.2208 (24.1 s)'
- '  epoch 0: loss 0.1138 accuracy 0.9673 switches 0.0548 of labels, accuracy 0.4927
  (69.6 s)'
- '  epoch 1: loss 0.0879 accuracy 0.9727 switches 0.0548 of labels, accuracy 0.6062
  (71.5 s)'
- '  epoch 2: loss 0.0782 accuracy 0.9752 switches 0.0548 of labels, accuracy 0.6466
  (69.6 s)'
- '  epoch 3: loss 0.0726 accuracy 0.9768 switches 0.0548 of labels, accuracy 0.6689
  (70.7 s)'
- 'round 4: eval 0.2131'
- kept round 2 (eval 0.2359)
