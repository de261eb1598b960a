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
  loss: 0.03077519724931982
  accuracy: 0.9905555555555555
  switch_accuracy: 0.5197860962566845
  switch_share: 0.017314814814814814
  collect_s: 19.71971845626831
  total_s: 102.70709705352783
  eval: 0.3005775
  kept: false
- round: 1
  beta: 0.5
  chunks: 17280
  rollout_coverage: 0.41187527777777777
  loss: 0.03539618651734458
  accuracy: 0.9899456018518519
  switch_accuracy: 0.5778505182760502
  switch_share: 0.021215277777777777
  collect_s: 32.48274755477905
  total_s: 140.964035987854
  eval: 0.388185
  kept: false
- round: 2
  beta: 0.25
  chunks: 25920
  rollout_coverage: 0.41969861111111106
  loss: 0.03965539367772915
  accuracy: 0.9892191358024691
  switch_accuracy: 0.5908753349907978
  switch_share: 0.023897376543209878
  collect_s: 16.7219078540802
  total_s: 90.77221608161926
  eval: 0.393435
  kept: true
- round: 3
  beta: 0.125
  chunks: 34560
  rollout_coverage: 0.41794833333333326
  loss: 0.049735007094012365
  accuracy: 0.9860196759259259
  switch_accuracy: 0.592578022554419
  switch_share: 0.03089236111111111
  collect_s: 22.697755813598633
  total_s: 135.3206067085266
  eval: 0.390775
  kept: false
- round: 4
  beta: 0.0
  chunks: 43200
  rollout_coverage: 0.38361222222222213
  loss: 0.08330170839274371
  accuracy: 0.9735069444444444
  switch_accuracy: 0.6617229343018244
  switch_share: 0.0655212962962963
  collect_s: 24.44395661354065
  total_s: 185.01615977287292
  eval: 0.35775
  kept: false
dagger_wall_s: 665.6
log:
- 'round 0: beta 1.000, rollout coverage 0.4275 (19.7 s)'
- '  epoch 0: loss 0.0953 accuracy 0.9804 switches 0.0173 of labels, accuracy 0.3922
  (13.4 s)'
- '  epoch 1: loss 0.0396 accuracy 0.9884 switches 0.0173 of labels, accuracy 0.4437
  (18.0 s)'
- '  epoch 2: loss 0.0353 accuracy 0.9894 switches 0.0173 of labels, accuracy 0.4737
  (14.7 s)'
- '  epoch 3: loss 0.0331 accuracy 0.9899 switches 0.0173 of labels, accuracy 0.4904
  (15.8 s)'
- '  epoch 4: loss 0.0316 accuracy 0.9903 switches 0.0173 of labels, accuracy 0.5094
  (10.3 s)'
- '  epoch 5: loss 0.0308 accuracy 0.9906 switches 0.0173 of labels, accuracy 0.5198
  (10.5 s)'
- 'round 0: eval 0.3006'
- 'round 1: beta 0.500, rollout coverage 0.4119 (32.5 s)'
- '  epoch 0: loss 0.0462 accuracy 0.9874 switches 0.0212 of labels, accuracy 0.4788
  (26.6 s)'
- '  epoch 1: loss 0.0410 accuracy 0.9887 switches 0.0212 of labels, accuracy 0.5316
  (31.7 s)'
- '  epoch 2: loss 0.0374 accuracy 0.9895 switches 0.0212 of labels, accuracy 0.5617
  (25.0 s)'
- '  epoch 3: loss 0.0354 accuracy 0.9899 switches 0.0212 of labels, accuracy 0.5779
  (21.9 s)'
- 'round 1: eval 0.3882'
- 'round 2: beta 0.250, rollout coverage 0.4197 (16.7 s)'
- '  epoch 0: loss 0.0493 accuracy 0.9873 switches 0.0239 of labels, accuracy 0.5262
  (16.5 s)'
- '  epoch 1: loss 0.0455 accuracy 0.9880 switches 0.0239 of labels, accuracy 0.5497
  (12.8 s)'
- '  epoch 2: loss 0.0420 accuracy 0.9886 switches 0.0239 of labels, accuracy 0.5725
  (13.0 s)'
- '  epoch 3: loss 0.0397 accuracy 0.9892 switches 0.0239 of labels, accuracy 0.5909
  (27.2 s)'
- 'round 2: eval 0.3934'
- 'round 3: beta 0.125, rollout coverage 0.4179 (22.7 s)'
- '  epoch 0: loss 0.0698 accuracy 0.9823 switches 0.0309 of labels, accuracy 0.4763
  (18.9 s)'
- '  epoch 1: loss 0.0602 accuracy 0.9840 switches 0.0309 of labels, accuracy 0.5340
  (37.5 s)'
- '  epoch 2: loss 0.0536 accuracy 0.9852 switches 0.0309 of labels, accuracy 0.5709
  (28.2 s)'
- '  epoch 3: loss 0.0497 accuracy 0.9860 switches 0.0309 of labels, accuracy 0.5926
  (21.8 s)'
- 'round 3: eval 0.3908'
- 'round 4: beta 0.000, rollout coverage 0.3836 (24.4 s)'
- '  epoch 0: loss 0.1352 accuracy 0.9613 switches 0.0655 of labels, accuracy 0.4851
  (47.4 s)'
- '  epoch 1: loss 0.1017 accuracy 0.9688 switches 0.0655 of labels, accuracy 0.6036
  (44.4 s)'
- '  epoch 2: loss 0.0898 accuracy 0.9718 switches 0.0655 of labels, accuracy 0.6427
  (29.2 s)'
- '  epoch 3: loss 0.0833 accuracy 0.9735 switches 0.0655 of labels, accuracy 0.6617
  (29.7 s)'
- 'round 4: eval 0.3578'
- kept round 2 (eval 0.3934)
