"""ROT: Regularized Optimal Transport for imitation learning."""
