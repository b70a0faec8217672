# Ours: the hierarchical reward plus an energy penalty of 1e-4 per joule (about -0.05 per task).
name: energy_aware
terms:
  task_completion: {tau: 1.0}
  time_efficiency: {k: 0.01}
  collaboration: {lam: 10.0, credit: team}
  energy: {mu: 1.0e-4}
