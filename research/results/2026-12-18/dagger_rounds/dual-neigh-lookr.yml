teacher: epg-lookahead-raster
settings:
  rounds: 1
  n_envs: 24
  chunk: 50
  burn_in: 10
  batch_chunks: 48
  epochs_first: 6
  epochs: 3
  learning_rate: 0.001
  beta_decay: 0.5
  sample: true
  switch_weight: 0.0
  refresh_states: true
  keep_best: true
  class_weight_power: 0.0
  batch_samples: 1024
  epoch_samples: 288000
  seed: 1
  n_uavs: []
  memory: false
eval_seeds:
- 500
- 501
- 502
- 503
- 504
- 505
- 506
- 507
eval_n_uavs:
- 12
rounds:
- round: 0
  beta: 1.0
  chunks: 5760
  rollout_coverage: 0.48430541666666665
  loss: 0.052410520719157326
  accuracy: 0.9834791666666667
  switch_accuracy: 0.4184759472115794
  switch_share: 0.02446875
  collect_s: 71.46756100654602
  total_s: 952.4171531200409
  eval: 0.27125875
  kept: true
- round: 1
  beta: 0.0
  chunks: 11520
  rollout_coverage: 0.25359875000000004
  loss: 0.2469969907022537
  accuracy: 0.9209503823138298
  switch_accuracy: 0.37869169196798236
  switch_share: 0.11291763630319149
  collect_s: 77.45238256454468
  total_s: 510.98846197128296
  eval: 0.18129375
  kept: false
dagger_wall_s: 1514.7
log:
- 'memory off: 4 LSTMs (recurrent weights 0, forget gate shut)'
- 'round 0: beta 1.000, rollout coverage 0.4843 (71.5 s)'
- '  epoch 0: loss 0.1541 accuracy 0.9599 switches 0.0245 of labels, accuracy 0.3437
  (148.9 s)'
- '  epoch 1: loss 0.0650 accuracy 0.9810 switches 0.0245 of labels, accuracy 0.3708
  (143.7 s)'
- '  epoch 2: loss 0.0598 accuracy 0.9819 switches 0.0245 of labels, accuracy 0.3847
  (142.7 s)'
- '  epoch 3: loss 0.0564 accuracy 0.9826 switches 0.0245 of labels, accuracy 0.3951
  (143.0 s)'
- '  epoch 4: loss 0.0538 accuracy 0.9832 switches 0.0245 of labels, accuracy 0.4111
  (155.5 s)'
- '  epoch 5: loss 0.0524 accuracy 0.9835 switches 0.0245 of labels, accuracy 0.4185
  (147.0 s)'
- 'round 0: eval 0.2713'
- 'round 1: beta 0.000, rollout coverage 0.2536 (77.5 s)'
- '  epoch 0: loss 0.3633 accuracy 0.9002 switches 0.1128 of labels, accuracy 0.1642
  (140.9 s)'
- '  epoch 1: loss 0.2839 accuracy 0.9107 switches 0.1132 of labels, accuracy 0.2835
  (143.7 s)'
- '  epoch 2: loss 0.2470 accuracy 0.9210 switches 0.1129 of labels, accuracy 0.3787
  (148.2 s)'
- 'round 1: eval 0.1813'
- kept round 0 (eval 0.2713)
