# Expert demos: the suite's scripted experts (Meta-World, Fetch, particle), or a trained expert
# (DMC: scripts/train_expert.py, then expert=trained or expert=<path>).
# The keys' types, defaults and docs: rot/run_settings.py's CollectSettings (this file's schema).
defaults:
  - collect_demos_schema
  - suite: metaworld
  - task: drawer_close
  - _self_

expert_path: ${weights_dir}/experts/${suite.name}_${task.name}/expert.pt   # expert=trained

hydra:
  run:
    dir: runs/collect_demos/${suite.name}_${task.name}/${now:%Y%m%d_%H%M%S}
  output_subdir: null
  job:
    chdir: false
