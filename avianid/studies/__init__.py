"""Things built from many runs: sweeps, modulation, joint compliance, reproduce, bench."""
