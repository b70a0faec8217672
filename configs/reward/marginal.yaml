# R = tau + t + c with the own-task term paid by marginal contribution: each completed task pays
# tau x the robot's lead at its claim (how much sooner it could reach the depot than any other
# robot able to lift the block, over 10 s, within [0, 1]; 1 when no other robot could).
name: marginal
terms:
  marginal_completion: {tau: 1.0}
  time_efficiency: {k: 0.01}
  collaboration: {lam: 10.0, credit: team}
