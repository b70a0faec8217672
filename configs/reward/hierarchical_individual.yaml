# R = tau + t + c with individual credit: the collaboration term counts only the robot's own blocks.
name: hierarchical_individual
terms:
  task_completion: {tau: 1.0}
  time_efficiency: {k: 0.01}
  collaboration: {lam: 10.0, credit: individual}
