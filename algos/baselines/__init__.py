"""Rule-based allocation baselines: random, greedy, PTQ, centralized planner, auction."""
