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
rank: false
rows:
- fields: 8
  samples: 96000
  epoch: 1
  train_first_block:
    all: 0.8885
    hold: 0.9899
    switch: 0.1938
    switch_kept_prev: 0.7402
    false_switch: 0.0101
  held_out:
    all: 0.8776
    hold: 0.9909
    switch: 0.136
    switch_kept_prev: 0.7953
    false_switch: 0.0091
  seconds: 5.4
- fields: 8
  samples: 96000
  epoch: 2
  train_first_block:
    all: 0.9144
    hold: 0.9896
    switch: 0.3991
    switch_kept_prev: 0.4482
    false_switch: 0.0104
  held_out:
    all: 0.8602
    hold: 0.9648
    switch: 0.1754
    switch_kept_prev: 0.7219
    false_switch: 0.0352
  seconds: 10.6
- fields: 8
  samples: 96000
  epoch: 4
  train_first_block:
    all: 0.9353
    hold: 0.9679
    switch: 0.7114
    switch_kept_prev: 0.1737
    false_switch: 0.0321
  held_out:
    all: 0.846
    hold: 0.9477
    switch: 0.1806
    switch_kept_prev: 0.6812
    false_switch: 0.0523
  seconds: 17.7
- fields: 32
  samples: 384000
  epoch: 1
  train_first_block:
    all: 0.9094
    hold: 0.9838
    switch: 0.3998
    switch_kept_prev: 0.4909
    false_switch: 0.0162
  held_out:
    all: 0.8719
    hold: 0.9809
    switch: 0.1589
    switch_kept_prev: 0.7606
    false_switch: 0.0191
  seconds: 11.1
- fields: 32
  samples: 384000
  epoch: 2
  train_first_block:
    all: 0.9376
    hold: 0.9841
    switch: 0.619
    switch_kept_prev: 0.2852
    false_switch: 0.0159
  held_out:
    all: 0.8715
    hold: 0.9812
    switch: 0.1542
    switch_kept_prev: 0.759
    false_switch: 0.0188
  seconds: 21.8
- fields: 32
  samples: 384000
  epoch: 4
  train_first_block:
    all: 0.9422
    hold: 0.9864
    switch: 0.6392
    switch_kept_prev: 0.2583
    false_switch: 0.0136
  held_out:
    all: 0.8744
    hold: 0.9816
    switch: 0.1732
    switch_kept_prev: 0.7337
    false_switch: 0.0184
  seconds: 40.7
wall_s: 101.5
