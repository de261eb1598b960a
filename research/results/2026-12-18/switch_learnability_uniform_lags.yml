card: policies/mlp_dagger-paper-uniform-U12-k1.zip
teacher: epg
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
train_fields: 7100-7227
test_fields: 7300-7315
width: 256
epochs: 4
lags:
- 1
- 2
- 4
- 8
rows:
- fields: 8
  samples: 96000
  epoch: 1
  train_first_block:
    all: 0.8885
    hold: 0.9901
    switch: 0.1924
    switch_kept_prev: 0.7408
    false_switch: 0.0099
  held_out:
    all: 0.8769
    hold: 0.9893
    switch: 0.1419
    switch_kept_prev: 0.7898
    false_switch: 0.0107
  seconds: 28.3
- fields: 8
  samples: 96000
  epoch: 2
  train_first_block:
    all: 0.9151
    hold: 0.9889
    switch: 0.41
    switch_kept_prev: 0.4437
    false_switch: 0.0111
  held_out:
    all: 0.853
    hold: 0.9551
    switch: 0.1848
    switch_kept_prev: 0.6992
    false_switch: 0.0449
  seconds: 54.4
- fields: 8
  samples: 96000
  epoch: 4
  train_first_block:
    all: 0.9412
    hold: 0.9801
    switch: 0.6745
    switch_kept_prev: 0.2318
    false_switch: 0.0199
  held_out:
    all: 0.8485
    hold: 0.9502
    switch: 0.1823
    switch_kept_prev: 0.6818
    false_switch: 0.0498
  seconds: 93.7
- fields: 32
  samples: 384000
  epoch: 1
  train_first_block:
    all: 0.9039
    hold: 0.9878
    switch: 0.3293
    switch_kept_prev: 0.6012
    false_switch: 0.0122
  held_out:
    all: 0.8773
    hold: 0.9862
    switch: 0.1645
    switch_kept_prev: 0.7661
    false_switch: 0.0138
  seconds: 56.3
- fields: 32
  samples: 384000
  epoch: 2
  train_first_block:
    all: 0.9386
    hold: 0.9873
    switch: 0.6044
    switch_kept_prev: 0.3064
    false_switch: 0.0127
  held_out:
    all: 0.8619
    hold: 0.9713
    switch: 0.146
    switch_kept_prev: 0.7515
    false_switch: 0.0287
  seconds: 112.3
- fields: 32
  samples: 384000
  epoch: 4
  train_first_block:
    all: 0.9406
    hold: 0.9824
    switch: 0.6539
    switch_kept_prev: 0.2391
    false_switch: 0.0176
  held_out:
    all: 0.8619
    hold: 0.969
    switch: 0.1617
    switch_kept_prev: 0.7327
    false_switch: 0.031
  seconds: 209.8
wall_s: 411.8
