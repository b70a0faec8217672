# R = tau + t + c with half the own-task pay flat and half by marginal contribution (see marginal.yaml).
name: marginal_half
terms:
  task_completion: {tau: 0.5}
  marginal_completion: {tau: 0.5}
  time_efficiency: {k: 0.01}
  collaboration: {lam: 10.0, credit: team}
