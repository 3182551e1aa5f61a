hydra:
  run:
    dir: runs/train_rot/${suite.name}_${task.name}_${obs_type}/${now:%Y%m%d_%H%M%S}_${hydra:runtime.choices.method}_s${seed}
  sweep:
    dir: runs/bench/methods_hammer/sweep
    subdir: ${hydra.job.num}_${hydra:runtime.choices.method}_${task.name}_s${seed}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params: null
  help:
    app_name: ${hydra.job.name}
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: '${hydra.help.header}

      == Configuration groups ==

      Compose your configuration from those groups (group=option)


      $APP_CONFIG_GROUPS


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      ${hydra.help.footer}

      '
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.sweep.dir=runs/bench/methods_hammer/sweep
    - hydra.mode=MULTIRUN
    task:
    - suite=metaworld
    - task=hammer
    - obs_type=features
    - num_demos=1
    - device=cpu
    - agent.hidden_dim=256
    - weights_dir=runs/bench/methods_hammer/weights
    - num_eval_episodes=20
    - use_tensorboard=False
    - seed=1
    - method=rot
    - num_train_frames=80000
    - eval_every_frames=5000
  job:
    name: train_rot
    chdir: false
    override_dirname: agent.hidden_dim=256,device=cpu,eval_every_frames=5000,method=rot,num_demos=1,num_eval_episodes=20,num_train_frames=80000,obs_type=features,seed=1,suite=metaworld,task=hammer,use_tensorboard=False,weights_dir=runs/bench/methods_hammer/weights
    id: '0'
    num: 0
    config_name: train_rot
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys: []
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: .
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: cfgs
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: runs/bench/methods_hammer/sweep/0_rot_hammer_s1
    choices:
      method: rot
      rewarder: sinkhorn_cosine
      agent: ddpg
      task: hammer
      suite: metaworld
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
