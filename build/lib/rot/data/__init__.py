"""The data a run learns from: demos (the file format, their pixels re-rendered from states, the
2022 importer, collection), episodes and their on-disk store, and the replay buffer."""
