"""The two phases and what they share: BC pretraining (``bc.py``), the ROT loop (``trainer.py``),
the builders that turn a config into the run's pieces (``factory.py``), checkpoints and exact
resume, evaluation and its schedule, the discount schedules, logging and videos."""
