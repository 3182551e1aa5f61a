# DAC (Kostrikov et al. 2019): a discriminator on the target feature processor's output, trained
# against expert (o, a) pairs with a gradient penalty (10); rewards logit D, recomputed for every
# replay batch. One discriminator step per agent update (expert batch: expert_batch_size). Every key
# is a field of rot/rewarders/dac.py (DACSettings), this file's schema; the discriminator's width,
# learning rate and pixel shift follow the agent's.
defaults:
  - dac_schema
  - _self_

hidden_dim: ${agent.hidden_dim}
lr: ${agent.lr}
augmentation_pad: ${agent.augmentation_pad}
