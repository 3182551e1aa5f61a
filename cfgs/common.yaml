# The keys pretrain_bc and train_rot share: their types, defaults and docs are
# rot/run_settings.py's RunSettings (each script's schema); here only the interpolations.
batch_size: ${oc.select:task.batch_size,256}   # Walker tasks: 512 (paper)
