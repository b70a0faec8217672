# Ablation: the hierarchical reward without the time efficiency term.
name: no_time
terms:
  task_completion: {tau: 1.0}
  collaboration: {lam: 10.0, credit: team}
