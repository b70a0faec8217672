"""Shipped configuration: scenarios, structures (installed as ``arl.configs``)."""
