"""The placing study (paper: Learning Experiments): scenarios, metrics, the runner and its report."""
