card: policies/mlp_dagger-paper-uniform-U12-k1.zip
teacher: epg
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
train_fields: 7100-7227
test_fields: 7300-7315
width: 1024
epochs: 4
rows:
- fields: 8
  samples: 96000
  epoch: 1
  train_first_block:
    all: 0.9076
    hold: 0.9936
    switch: 0.3189
    switch_kept_prev: 0.586
    false_switch: 0.0064
  held_out:
    all: 0.8755
    hold: 0.9875
    switch: 0.1427
    switch_kept_prev: 0.788
    false_switch: 0.0125
  seconds: 90.1
- fields: 8
  samples: 96000
  epoch: 2
  train_first_block:
    all: 0.9291
    hold: 0.9568
    switch: 0.739
    switch_kept_prev: 0.125
    false_switch: 0.0432
  held_out:
    all: 0.8474
    hold: 0.947
    switch: 0.1957
    switch_kept_prev: 0.6648
    false_switch: 0.053
  seconds: 180.9
- fields: 8
  samples: 96000
  epoch: 4
  train_first_block:
    all: 0.9441
    hold: 0.9801
    switch: 0.6981
    switch_kept_prev: 0.2078
    false_switch: 0.0199
  held_out:
    all: 0.8613
    hold: 0.9684
    switch: 0.1598
    switch_kept_prev: 0.746
    false_switch: 0.0316
  seconds: 315.8
wall_s: 350.4
