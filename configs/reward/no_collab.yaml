# Ablation: the hierarchical reward without the collaboration term.
name: no_collab
terms:
  task_completion: {tau: 1.0}
  time_efficiency: {k: 0.01}
