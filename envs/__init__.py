"""The construction site simulator (imported as ``arl.envs``)."""
