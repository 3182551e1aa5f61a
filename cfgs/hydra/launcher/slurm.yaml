# SLURM through submitit (docs/cluster.md):
#   python scripts/train_rot.py -m hydra/launcher=slurm method=rot,ot seed=1,2,3
# One job per run, as one job array. Each job's resources follow the sweep's obs_type from the
# `slurm` keys (rot/run_settings.py: SlurmSettings; features: one core, no GPU; pixels: a GPU;
# slurm.pixels.mem_gb=64 on the command line), so a sweep over obs_type is refused: send one
# command per obs type. Cluster settings go on the command line
# or here: hydra.launcher.partition=<p>, hydra.launcher.account=<a>, hydra.launcher.qos=<q>.
# Without SLURM accounting, job states come from scontrol instead of sacct (rot/launch/slurm.py:
# the SlurmSweep callback of train_rot.yaml and pretrain_bc.yaml).
defaults:
  - submitit_slurm

partition: null               # null: the cluster's default partition
cpus_per_task: ${slurm.${obs_type}.cpus_per_task}
gpus_per_node: ${slurm.${obs_type}.gpus_per_node}
mem_gb: ${slurm.${obs_type}.mem_gb}
timeout_min: ${slurm.timeout_min}
array_parallelism: ${slurm.array_parallelism}
nodes: 1
tasks_per_node: 1
# torch uses as many threads as the job has cores (not the node's)
setup: ["export OMP_NUM_THREADS=${slurm.${obs_type}.cpus_per_task} MKL_NUM_THREADS=${slurm.${obs_type}.cpus_per_task}"]
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
