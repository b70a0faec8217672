"""Allocation methods: learned agents and baselines (imported as ``arl.algos``)."""
