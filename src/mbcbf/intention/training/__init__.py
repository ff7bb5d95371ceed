"""Training the intention model: data sets (simulated episodes, families, bags), training, evaluation and the
model card.  Imports the simulator; the robot's inference layer (mbcbf.intention: features, model,
predictor, runtime) imports nothing from here."""
