teacher: greedy
settings:
  rounds: 4
  n_envs: 24
  chunk: 25
  burn_in: 5
  batch_chunks: 16
  epochs_first: 4
  epochs: 2
eval_seeds:
- 10000
- 10001
- 10002
- 10003
- 10004
rounds:
- round: 0
  beta: 1.0
  chunks: 11520
  rollout_coverage: 0.19216857102887772
  loss: 0.02395899766124785
  accuracy: 0.9940798611111111
  switch_accuracy: 0.5049818840579711
  switch_share: 0.009583333333333333
  collect_s: 34.44559836387634
  total_s: 165.26989841461182
  eval: 0.07957040760161943
- round: 1
  beta: 0.5
  chunks: 23040
  rollout_coverage: 0.16970513504472154
  loss: 0.028348728153524565
  accuracy: 0.9913628472222222
  switch_accuracy: 0.5308097338835919
  switch_share: 0.015249565972222223
  collect_s: 12.258185863494873
  total_s: 192.87370491027832
  eval: 0.08578521334437665
- round: 2
  beta: 0.25
  chunks: 34560
  rollout_coverage: 0.1534924509623429
  loss: 0.039062007097840655
  accuracy: 0.9876692708333333
  switch_accuracy: 0.5203192550714998
  switch_share: 0.021752025462962964
  collect_s: 18.85757064819336
  total_s: 287.82047629356384
  eval: 0.10882787350872125
- round: 3
  beta: 0.125
  chunks: 46080
  rollout_coverage: 0.12863982301204457
  loss: 0.07400054292661985
  accuracy: 0.9771267361111111
  switch_accuracy: 0.4606543674249209
  switch_share: 0.03634765625
  collect_s: 21.5726420879364
  total_s: 444.6862416267395
  eval: 0.11254065303860057
- round: 4
  beta: 0.0
  chunks: 57600
  rollout_coverage: 0.08224150015204316
  loss: 0.07135163175144246
  accuracy: 0.9820486111111111
  switch_accuracy: 0.6492591557170814
  switch_share: 0.046575520833333335
  collect_s: 22.777074337005615
  total_s: 464.1119792461395
  eval: 0.12706588431891497
dagger_wall_s: 1585.6
critic_warmup:
  timesteps: 400000
  wall_s: 75.4
log:
- 'round 0: beta 1.000, rollout coverage 0.1922 (34.4 s)'
- '  epoch 0: loss 0.1875 accuracy 0.9529 switches 0.0096 of labels, accuracy 0.3356
  (29.2 s)'
- '  epoch 1: loss 0.0307 accuracy 0.9934 switches 0.0096 of labels, accuracy 0.4366
  (26.5 s)'
- '  epoch 2: loss 0.0252 accuracy 0.9941 switches 0.0096 of labels, accuracy 0.5032
  (27.5 s)'
- '  epoch 3: loss 0.0240 accuracy 0.9941 switches 0.0096 of labels, accuracy 0.5050
  (30.0 s)'
- 'round 0: eval 0.0796'
- 'round 1: beta 0.500, rollout coverage 0.1697 (12.3 s)'
- '  epoch 0: loss 0.0355 accuracy 0.9903 switches 0.0152 of labels, accuracy 0.4651
  (70.0 s)'
- '  epoch 1: loss 0.0283 accuracy 0.9914 switches 0.0152 of labels, accuracy 0.5308
  (76.6 s)'
- 'round 1: eval 0.0858'
- 'round 2: beta 0.250, rollout coverage 0.1535 (18.9 s)'
- '  epoch 0: loss 0.0420 accuracy 0.9872 switches 0.0218 of labels, accuracy 0.5016
  (115.2 s)'
- '  epoch 1: loss 0.0391 accuracy 0.9877 switches 0.0218 of labels, accuracy 0.5203
  (94.2 s)'
- 'round 2: eval 0.1088'
- 'round 3: beta 0.125, rollout coverage 0.1286 (21.6 s)'
- '  epoch 0: loss 0.0830 accuracy 0.9751 switches 0.0363 of labels, accuracy 0.4152
  (158.2 s)'
- '  epoch 1: loss 0.0740 accuracy 0.9771 switches 0.0363 of labels, accuracy 0.4607
  (182.6 s)'
- 'round 3: eval 0.1125'
- 'round 4: beta 0.000, rollout coverage 0.0822 (22.8 s)'
- '  epoch 0: loss 0.0950 accuracy 0.9743 switches 0.0466 of labels, accuracy 0.5068
  (143.9 s)'
- '  epoch 1: loss 0.0714 accuracy 0.9820 switches 0.0466 of labels, accuracy 0.6493
  (188.7 s)'
- 'round 4: eval 0.1271'
