# The paper's R = tau + t + c: task completion, time efficiency, collaboration (team credit).
name: hierarchical
terms:
  task_completion: {tau: 1.0}
  time_efficiency: {k: 0.01}
  collaboration: {lam: 10.0, credit: team}
