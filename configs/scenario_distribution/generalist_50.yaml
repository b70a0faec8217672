# A training distribution at 50 robots (issue 11 §3, a learner retrained at the largest team size):
# the generalist's structures and features with a team of 50. Only a shared network trains on it;
# it is evaluated on the scalability grid (configs/suite/scalability.yaml), whose boxes it never
# trains on, against the 5/10/20-robot iql_shared playing the same cells zero-shot.
name: generalist_50
extends: generalist
choose:
  n_robots: [50]
