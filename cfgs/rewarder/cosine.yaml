# Step-aligned cosine distance to the closest demo, no OT (an ablation of the OT reward;
# the 2022 code's 'cosine' reward): r_t = -scale * cost(o_t, e_min(t, T_e)), target features.
_target_: rot.rewarders.StepwiseRewarder
cost: cosine
scale: 1.0
auto_scale: true          # after the first episode: scale = scale_factor / |sum_t r_t|
scale_factor: 10
target_update_frames: 20000
encode_batch_size: 512
