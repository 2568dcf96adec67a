"""Pseudo-observations: the robot's tour, image features, utterances and their counts; the reader of
recorded SpCoMapping session files."""
