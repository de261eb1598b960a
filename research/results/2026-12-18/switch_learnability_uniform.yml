card: policies/mlp_dagger-paper-uniform-U12-k1.zip
teacher: epg
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
train_fields: 7100-7227
test_fields: 7300-7315
width: 256
epochs: 4
rows:
- fields: 8
  samples: 96000
  epoch: 1
  train_first_block:
    all: 0.8883
    hold: 0.9895
    switch: 0.195
    switch_kept_prev: 0.739
    false_switch: 0.0105
  held_out:
    all: 0.8785
    hold: 0.9917
    switch: 0.1373
    switch_kept_prev: 0.7957
    false_switch: 0.0083
  seconds: 14.9
- fields: 8
  samples: 96000
  epoch: 2
  train_first_block:
    all: 0.9084
    hold: 0.9886
    switch: 0.3592
    switch_kept_prev: 0.4895
    false_switch: 0.0114
  held_out:
    all: 0.8652
    hold: 0.9724
    switch: 0.164
    switch_kept_prev: 0.7324
    false_switch: 0.0276
  seconds: 30.3
- fields: 8
  samples: 96000
  epoch: 4
  train_first_block:
    all: 0.9432
    hold: 0.99
    switch: 0.6225
    switch_kept_prev: 0.2813
    false_switch: 0.01
  held_out:
    all: 0.8659
    hold: 0.9746
    switch: 0.1546
    switch_kept_prev: 0.7452
    false_switch: 0.0254
  seconds: 52.0
- fields: 32
  samples: 384000
  epoch: 1
  train_first_block:
    all: 0.9058
    hold: 0.9809
    switch: 0.3916
    switch_kept_prev: 0.5012
    false_switch: 0.0191
  held_out:
    all: 0.8777
    hold: 0.9838
    switch: 0.1832
    switch_kept_prev: 0.7402
    false_switch: 0.0162
  seconds: 26.4
- fields: 32
  samples: 384000
  epoch: 2
  train_first_block:
    all: 0.9356
    hold: 0.9753
    switch: 0.6637
    switch_kept_prev: 0.2125
    false_switch: 0.0247
  held_out:
    all: 0.8557
    hold: 0.9561
    switch: 0.1989
    switch_kept_prev: 0.685
    false_switch: 0.0439
  seconds: 56.7
- fields: 32
  samples: 384000
  epoch: 4
  train_first_block:
    all: 0.9415
    hold: 0.9752
    switch: 0.7108
    switch_kept_prev: 0.2013
    false_switch: 0.0248
  held_out:
    all: 0.8609
    hold: 0.9616
    switch: 0.2016
    switch_kept_prev: 0.6963
    false_switch: 0.0384
  seconds: 118.8
- fields: 128
  samples: 1536000
  epoch: 1
  train_first_block:
    all: 0.9243
    hold: 0.9828
    switch: 0.5231
    switch_kept_prev: 0.3867
    false_switch: 0.0172
  held_out:
    all: 0.8701
    hold: 0.9825
    switch: 0.1348
    switch_kept_prev: 0.8013
    false_switch: 0.0175
  seconds: 117.7
- fields: 128
  samples: 1536000
  epoch: 2
  train_first_block:
    all: 0.9365
    hold: 0.975
    switch: 0.673
    switch_kept_prev: 0.2325
    false_switch: 0.025
  held_out:
    all: 0.8689
    hold: 0.9704
    switch: 0.2047
    switch_kept_prev: 0.7115
    false_switch: 0.0296
  seconds: 225.9
- fields: 128
  samples: 1536000
  epoch: 4
  train_first_block:
    all: 0.9451
    hold: 0.9825
    switch: 0.689
    switch_kept_prev: 0.2259
    false_switch: 0.0175
  held_out:
    all: 0.8742
    hold: 0.9775
    switch: 0.1976
    switch_kept_prev: 0.7071
    false_switch: 0.0225
  seconds: 424.7
wall_s: 876.6
