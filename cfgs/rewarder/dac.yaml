# DAC (Kostrikov et al. 2019): a discriminator on the target feature processor's output, trained
# against expert (o, a) pairs with a gradient penalty; rewards logit D, recomputed for every
# replay batch. One discriminator step per agent update (expert batch: expert_batch_size).
_target_: rot.rewarders.DACRewarder
hidden_dim: ${agent.hidden_dim}
lr: ${agent.lr}
grad_penalty: 10
use_actions: false        # false: reward of o_{t+1} (as OT); true: of (o_t, a_t), DAC's form
augmentation_pad: ${agent.augmentation_pad}   # pixels: random shift in the discriminator's step
scale: 1.0
target_update_frames: 20000
encode_batch_size: 512
