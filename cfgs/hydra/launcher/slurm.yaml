# SLURM through submitit: python scripts/train_rot.py -m hydra/launcher=slurm method=rot,ot seed=1,2,3
# Set the cluster's values here or on the command line (hydra.launcher.partition=...).
defaults:
  - submitit_slurm

partition: gpu
gpus_per_node: 1
cpus_per_task: 8
mem_gb: 32
timeout_min: 1440
nodes: 1
tasks_per_node: 1
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
