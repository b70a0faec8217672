# Ablation: only the task completion term.
name: completion_only
terms:
  task_completion: {tau: 1.0}
