"""Where batch jobs run: a pool of local processes (the default) or a Ray cluster.

Both run a module-level function over a list of argument tuples, hand each result to the
caller in the caller's process as it arrives, and forward progress messages from the jobs;
what a job computes never depends on where it ran."""
