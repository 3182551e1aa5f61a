# Keys shared by every script (composed into each via its defaults list).
seed: 1
device: auto                 # auto | cpu | cuda
obs_type: features           # features | pixels
num_demos: 1
demo_dir: expert_demos       # relative paths are from the repository root
demo_path: null              # default: <demo_dir>/<suite>/<task>/demos.npz
cache_dir: null              # demo pixels rendered from states (rot/data/demo_frames.py); null: $ROT_CACHE_DIR or ~/.cache/rot
weights_dir: weights
bc_checkpoint: null          # default: <weights_dir>/<suite>_<obs_type>/<task>/seed<seed>/bc.pt
eval_seed_offset: 1000       # eval env seed = seed + offset (its episodes are fixed per run)
eval_variation_seed: null    # null: evaluate on the run's task variations (MT1); an int: held-out set
num_eval_episodes: 10
final_eval_episodes: null    # train_rot's last eval; null: num_eval_episodes, as every other eval
save_video: false
use_tensorboard: true
batch_size: ${oc.select:task.batch_size,256}   # Walker tasks: 512 (paper)
debug: false                 # true: a user error raises with its traceback (default: one line)
tune_malloc: true            # keep freed memory for reuse (glibc; benchmarks/perf/update_step.py)
# Per-job resources of hydra/launcher=slurm (cfgs/hydra/launcher/slurm.yaml), by obs_type
slurm:
  features: {cpus_per_task: 1, gpus_per_node: 0, mem_gb: 4}   # small MLPs: one core each
  pixels: {cpus_per_task: 4, gpus_per_node: 1, mem_gb: 32}    # CNN updates and rendering
  timeout_min: 1440           # a job is killed after this; rerun the sweep to resume it
  array_parallelism: 256      # at most this many of a sweep's jobs run at once (the array's %)
