# Sinkhorn OT reward with a euclidean cost on the target feature processor.
_target_: rot.rewarders.OTRewarder
cost: euclidean
epsilon: 0.01
num_iters: 100
tol: 0.0                  # > 0: stop once the column marginals are within tol (relative)
precision: mixed          # float64 costs, float32 kernel iterations: rewards ~1e-7 from float64
scale: 1.0
auto_scale: true          # after the first episode: scale = scale_factor / |sum_t r_t|
scale_factor: 10
target_update_frames: 20000
encode_batch_size: 512
