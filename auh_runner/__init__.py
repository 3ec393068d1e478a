"""Where work runs: one machine or a Ray cluster, with retries (a dependency of hydro and agents, of nothing)."""
