"""ARL-DTA: decentralized multi-agent RL for dynamic task allocation in robotic construction."""
