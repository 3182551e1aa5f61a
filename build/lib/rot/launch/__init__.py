"""Starting many runs: the sweep callback and launchers (local, SLURM), the studies runner
(``python -m rot.launch.study``) and the one-line error handler of the scripts."""
