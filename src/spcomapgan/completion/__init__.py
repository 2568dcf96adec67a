"""Map completion: conditions C_tmp, rule-based baselines, the generator networks, their training and checkpoints."""
