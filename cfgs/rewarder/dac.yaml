# DAC (Kostrikov et al. 2019): a discriminator on the target feature processor's output, trained
# against expert (o, a) pairs with a gradient penalty; rewards logit D, recomputed for every
# replay batch. One discriminator step per agent update (expert batch: expert_batch_size).
_target_: rot.rewarders.DACRewarder
hidden_dim: ${agent.hidden_dim}
lr: ${agent.lr}
grad_penalty: 10
use_actions: false        # true: discriminate (o, a); the actions join after the trunk
scale: 1.0
target_update_frames: 20000
encode_batch_size: 512
