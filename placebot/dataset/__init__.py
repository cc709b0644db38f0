"""The study's dataset: candidates per pair and split, labelled by simulation and rules."""
