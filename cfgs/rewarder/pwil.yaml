# PWIL (Dadashi et al., ICLR 2021): greedy step-by-step coupling to all demos' steps, reward
# alpha * exp(-beta * T / sqrt(d) * c_t), standardised target features (rot/rewarders/pwil.py).
_target_: rot.rewarders.PWILRewarder
alpha: 5.0
beta: 5.0
standardize: true         # by the expert atoms' mean and std (PWIL's StandardScaler)
target_update_frames: 20000   # refresh the target features every this-many frames; null: never
encode_batch_size: 512
