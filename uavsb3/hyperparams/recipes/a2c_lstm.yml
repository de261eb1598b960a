# a2c_lstm: the paper's A2C-LSTM with the dual CNN-LSTM, warm-started by DAgger from greedy,
# the critic warmed up with the actor frozen, then A2C from reward (the shipped cards'
# commands). Stage kind train runs uavsb3.training.run.train.
family: a2c_lstm
description: DAgger from greedy into a small dual CNN-LSTM, critic warm-up, then A2C from reward
cells:
  - match: {}
    stages:
      - name: a2c_lstm
        kind: train
        args: {algo: a2c_lstm, hyperparams: a2c_lstm_recipe.yml, warm_start: greedy,
               critic_warmup: 400000, timesteps: 1500000, seed: 500000, eval_freq: 500000,
               eval_seeds: 10000-10004,
               set: {warm_start.epochs: 2, policy_kwargs.lstm_hidden_size: 64,
                     policy_kwargs.branch_features_dim: 64, policy_kwargs.conv_channels: [16, 32],
                     learning_rate: 1.0e-4, critic_learning_rate: 5.0e-4, ent_coef: 0.001}}
