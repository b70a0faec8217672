# The training distribution of the generalist iql_shared (issue 10 §5): the generalist's
# structures and features, with teams of 5, 10 and 20 robots. The env pads every site to 20 agent
# slots (envs/core.py MixtureCore); only a shared network trains on it. 50 robots are never drawn:
# they are evaluated zero-shot (configs/suite/teams.yaml).
name: generalist_teams
extends: generalist
choose:
  n_robots: [5, 10, 20]
