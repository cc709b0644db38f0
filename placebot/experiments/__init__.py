"""The paper's robot experiments (Table V) on the simulated cell: ``placebot experiment robot``."""
