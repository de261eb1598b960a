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
  rollout_coverage: 0.35191958333333334
  loss: 0.02473159197260328
  accuracy: 0.9931684027777777
  switch_accuracy: 0.31326530612244896
  switch_share: 0.008506944444444444
  collect_s: 34.316672801971436
  total_s: 171.7380394935608
  eval: 0.18900999999999998
- round: 1
  beta: 0.5
  chunks: 23040
  rollout_coverage: 0.33285750000000003
  loss: 0.030479203466549937
  accuracy: 0.9903971354166666
  switch_accuracy: 0.5857666259575885
  switch_share: 0.01954644097222222
  collect_s: 13.442164659500122
  total_s: 199.73035144805908
  eval: 0.18658000000000002
- round: 2
  beta: 0.25
  chunks: 34560
  rollout_coverage: 0.31232458333333335
  loss: 0.039530853424390375
  accuracy: 0.9869212962962963
  switch_accuracy: 0.5197875837653306
  switch_share: 0.022884837962962964
  collect_s: 18.78537106513977
  total_s: 287.2458772659302
  eval: 0.212254
- round: 3
  beta: 0.125
  chunks: 46080
  rollout_coverage: 0.2959779166666667
  loss: 0.04307465161498385
  accuracy: 0.9846896701388889
  switch_accuracy: 0.4783406915242383
  switch_share: 0.024823133680555557
  collect_s: 20.773662090301514
  total_s: 453.544796705246
  eval: 0.228688
- round: 4
  beta: 0.0
  chunks: 57600
  rollout_coverage: 0.22687041666666666
  loss: 0.053963995002096046
  accuracy: 0.9802881944444445
  switch_accuracy: 0.42705851204659784
  switch_share: 0.0295078125
  collect_s: 23.898974895477295
  total_s: 480.4681577682495
  eval: 0.22936399999999998
dagger_wall_s: 1622.4
critic_warmup:
  timesteps: 400000
  wall_s: 77.2
log:
- 'round 0: beta 1.000, rollout coverage 0.3519 (34.3 s)'
- '  epoch 0: loss 0.2157 accuracy 0.9329 switches 0.0085 of labels, accuracy 0.3276
  (30.0 s)'
- '  epoch 1: loss 0.0356 accuracy 0.9930 switches 0.0085 of labels, accuracy 0.2949
  (29.4 s)'
- '  epoch 2: loss 0.0298 accuracy 0.9930 switches 0.0085 of labels, accuracy 0.2959
  (28.3 s)'
- '  epoch 3: loss 0.0247 accuracy 0.9932 switches 0.0085 of labels, accuracy 0.3133
  (30.8 s)'
- 'round 0: eval 0.1890'
- 'round 1: beta 0.500, rollout coverage 0.3329 (13.4 s)'
- '  epoch 0: loss 0.0416 accuracy 0.9884 switches 0.0195 of labels, accuracy 0.4874
  (74.8 s)'
- '  epoch 1: loss 0.0305 accuracy 0.9904 switches 0.0195 of labels, accuracy 0.5858
  (78.6 s)'
- 'round 1: eval 0.1866'
- 'round 2: beta 0.250, rollout coverage 0.3123 (18.8 s)'
- '  epoch 0: loss 0.0440 accuracy 0.9864 switches 0.0229 of labels, accuracy 0.4973
  (115.9 s)'
- '  epoch 1: loss 0.0395 accuracy 0.9869 switches 0.0229 of labels, accuracy 0.5198
  (94.9 s)'
- 'round 2: eval 0.2123'
- 'round 3: beta 0.125, rollout coverage 0.2960 (20.8 s)'
- '  epoch 0: loss 0.0457 accuracy 0.9842 switches 0.0248 of labels, accuracy 0.4645
  (157.3 s)'
- '  epoch 1: loss 0.0431 accuracy 0.9847 switches 0.0248 of labels, accuracy 0.4783
  (191.8 s)'
- 'round 3: eval 0.2287'
- 'round 4: beta 0.000, rollout coverage 0.2269 (23.9 s)'
- '  epoch 0: loss 0.0561 accuracy 0.9799 switches 0.0295 of labels, accuracy 0.4151
  (147.5 s)'
- '  epoch 1: loss 0.0540 accuracy 0.9803 switches 0.0295 of labels, accuracy 0.4271
  (203.3 s)'
- 'round 4: eval 0.2294'
