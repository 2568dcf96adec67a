"""Pseudo-observations: the robot's tour, image features, utterances and their counts."""
