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
  class_weight_power: 0.0
  batch_samples: 1024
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
  loss: 0.022794908205116236
  accuracy: 0.9937337962962963
  switch_accuracy: 0.5988149180899268
  switch_share: 0.013282407407407408
  collect_s: 69.63948202133179
  total_s: 252.06835842132568
  eval: 0.14815169048790217
- round: 1
  beta: 0.5
  chunks: 17280
  rollout_coverage: 0.23078458981850794
  loss: 0.027663419570635867
  accuracy: 0.9925983796296296
  switch_accuracy: 0.627695949500263
  switch_share: 0.01760185185185185
  collect_s: 31.38458275794983
  total_s: 162.06267142295837
  eval: 0.20868020334440737
- round: 2
  beta: 0.25
  chunks: 25920
  rollout_coverage: 0.23474718076295456
  loss: 0.03185493549410208
  accuracy: 0.9918487654320988
  switch_accuracy: 0.6269862854034733
  switch_share: 0.01986033950617284
  collect_s: 13.78710389137268
  total_s: 231.33901596069336
  eval: 0.22396489202013256
- round: 3
  beta: 0.125
  chunks: 34560
  rollout_coverage: 0.23754080178032977
  loss: 0.037467834806000744
  accuracy: 0.9902760416666667
  switch_accuracy: 0.607482021599138
  switch_share: 0.023095486111111112
  collect_s: 41.30145597457886
  total_s: 270.05834436416626
  eval: 0.22812111231831814
- round: 4
  beta: 0.0
  chunks: 43200
  rollout_coverage: 0.21566318162761047
  loss: 0.06549906274919157
  accuracy: 0.9788129629629629
  switch_accuracy: 0.5407261354364972
  switch_share: 0.040855555555555555
  collect_s: 28.39578866958618
  total_s: 292.31049036979675
  eval: 0.22888564042664544
dagger_wall_s: 1229.9
log:
- 'round 0: beta 1.000, rollout coverage 0.2281 (69.6 s)'
- '  epoch 0: loss 0.0977 accuracy 0.9757 switches 0.0133 of labels, accuracy 0.4664
  (31.5 s)'
- '  epoch 1: loss 0.0302 accuracy 0.9919 switches 0.0133 of labels, accuracy 0.4995
  (36.5 s)'
- '  epoch 2: loss 0.0267 accuracy 0.9927 switches 0.0133 of labels, accuracy 0.5347
  (25.9 s)'
- '  epoch 3: loss 0.0249 accuracy 0.9932 switches 0.0133 of labels, accuracy 0.5654
  (22.9 s)'
- '  epoch 4: loss 0.0235 accuracy 0.9936 switches 0.0133 of labels, accuracy 0.5910
  (32.7 s)'
- '  epoch 5: loss 0.0228 accuracy 0.9937 switches 0.0133 of labels, accuracy 0.5988
  (31.1 s)'
- 'round 0: eval 0.1482'
- 'round 1: beta 0.500, rollout coverage 0.2308 (31.4 s)'
- '  epoch 0: loss 0.0389 accuracy 0.9902 switches 0.0176 of labels, accuracy 0.5099
  (29.8 s)'
- '  epoch 1: loss 0.0334 accuracy 0.9914 switches 0.0176 of labels, accuracy 0.5761
  (33.3 s)'
- '  epoch 2: loss 0.0297 accuracy 0.9921 switches 0.0176 of labels, accuracy 0.6063
  (29.0 s)'
- '  epoch 3: loss 0.0277 accuracy 0.9926 switches 0.0176 of labels, accuracy 0.6277
  (36.2 s)'
- 'round 1: eval 0.2087'
- 'round 2: beta 0.250, rollout coverage 0.2347 (13.8 s)'
- '  epoch 0: loss 0.0415 accuracy 0.9901 switches 0.0199 of labels, accuracy 0.5586
  (47.7 s)'
- '  epoch 1: loss 0.0375 accuracy 0.9907 switches 0.0199 of labels, accuracy 0.5824
  (46.4 s)'
- '  epoch 2: loss 0.0342 accuracy 0.9913 switches 0.0199 of labels, accuracy 0.6071
  (59.5 s)'
- '  epoch 3: loss 0.0319 accuracy 0.9918 switches 0.0199 of labels, accuracy 0.6270
  (58.0 s)'
- 'round 2: eval 0.2240'
- 'round 3: beta 0.125, rollout coverage 0.2375 (41.3 s)'
- '  epoch 0: loss 0.0508 accuracy 0.9881 switches 0.0231 of labels, accuracy 0.5312
  (61.8 s)'
- '  epoch 1: loss 0.0451 accuracy 0.9888 switches 0.0231 of labels, accuracy 0.5584
  (40.3 s)'
- '  epoch 2: loss 0.0405 accuracy 0.9897 switches 0.0231 of labels, accuracy 0.5865
  (56.6 s)'
- '  epoch 3: loss 0.0375 accuracy 0.9903 switches 0.0231 of labels, accuracy 0.6075
  (59.4 s)'
- 'round 3: eval 0.2281'
- 'round 4: beta 0.000, rollout coverage 0.2157 (28.4 s)'
- '  epoch 0: loss 0.0990 accuracy 0.9735 switches 0.0409 of labels, accuracy 0.4117
  (71.1 s)'
- '  epoch 1: loss 0.0780 accuracy 0.9763 switches 0.0409 of labels, accuracy 0.4931
  (64.4 s)'
- '  epoch 2: loss 0.0701 accuracy 0.9777 switches 0.0409 of labels, accuracy 0.5240
  (72.4 s)'
- '  epoch 3: loss 0.0655 accuracy 0.9788 switches 0.0409 of labels, accuracy 0.5407
  (46.6 s)'
- 'round 4: eval 0.2289'
