card: policies/mlp_dagger-paper-uniform-U12-k1.zip
teacher: epg
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
train_fields: 7100-7227
test_fields: 7300-7315
width: 256
epochs: 4
lags: []
rank: true
rows:
- fields: 8
  samples: 96000
  epoch: 1
  train_first_block:
    all: 0.8886
    hold: 0.9901
    switch: 0.1933
    switch_kept_prev: 0.7378
    false_switch: 0.0099
  held_out:
    all: 0.8778
    hold: 0.9908
    switch: 0.1377
    switch_kept_prev: 0.7951
    false_switch: 0.0092
  seconds: 5.2
- fields: 8
  samples: 96000
  epoch: 2
  train_first_block:
    all: 0.9072
    hold: 0.9912
    switch: 0.3321
    switch_kept_prev: 0.5312
    false_switch: 0.0088
  held_out:
    all: 0.8612
    hold: 0.9681
    switch: 0.1611
    switch_kept_prev: 0.7249
    false_switch: 0.0319
  seconds: 10.2
- fields: 8
  samples: 96000
  epoch: 4
  train_first_block:
    all: 0.9402
    hold: 0.9732
    switch: 0.7142
    switch_kept_prev: 0.1594
    false_switch: 0.0268
  held_out:
    all: 0.8488
    hold: 0.9473
    switch: 0.204
    switch_kept_prev: 0.6669
    false_switch: 0.0527
  seconds: 17.1
- fields: 32
  samples: 384000
  epoch: 1
  train_first_block:
    all: 0.9058
    hold: 0.9851
    switch: 0.3625
    switch_kept_prev: 0.5333
    false_switch: 0.0149
  held_out:
    all: 0.8776
    hold: 0.9823
    switch: 0.1923
    switch_kept_prev: 0.722
    false_switch: 0.0177
  seconds: 10.7
- fields: 32
  samples: 384000
  epoch: 2
  train_first_block:
    all: 0.942
    hold: 0.9834
    switch: 0.6582
    switch_kept_prev: 0.2255
    false_switch: 0.0166
  held_out:
    all: 0.8588
    hold: 0.9636
    switch: 0.1729
    switch_kept_prev: 0.7146
    false_switch: 0.0364
  seconds: 21.1
- fields: 32
  samples: 384000
  epoch: 4
  train_first_block:
    all: 0.9485
    hold: 0.9854
    switch: 0.6951
    switch_kept_prev: 0.1914
    false_switch: 0.0146
  held_out:
    all: 0.8637
    hold: 0.969
    switch: 0.175
    switch_kept_prev: 0.7051
    false_switch: 0.031
  seconds: 38.7
wall_s: 92.0
