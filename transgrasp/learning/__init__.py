"""Training the learned perception methods (`transgrasp train`): the set read for training,
the U-Nets' loop, the LDA model's fit."""
