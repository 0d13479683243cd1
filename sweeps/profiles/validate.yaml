# make validate: about an hour on 2 cores. Table 1's nets (256 units); our SAC takes the
# squashed policy here, like SB3's, so the two implement the same algorithm.
total_steps: 10000
warmup_steps: 1000
policy: squashed
eval_interval: 1000
eval_episodes: 5
qbias_every: 5
checkpoint_every: 5000
