# The robustness sweep of issue 11 §2: each fault varied alone from the scenario's own settings,
# every method on the same episodes at every level. Run:
#   arl benchmark sweep=robustness env=site10x100 'algos=[ptq,planner,lookahead,cbba,auction,greedy]' params=allocation eval.episodes=20
name: robustness
doc: downtime 0-40%, permanent failures 0-30%, communication dropout 0-0.5, sensor noise 0-0.4
axes:
  downtime: {field: downtime_fraction, values: [0.0, 0.1, 0.2, 0.3, 0.4]}
  permanent: {field: permanent_fraction, values: [0.0, 0.1, 0.2, 0.3]}
  comm_dropout: {field: comm_dropout, values: [0.0, 0.1, 0.25, 0.5]}
  sensor_noise: {field: sensor_noise, values: [0.0, 0.1, 0.2, 0.4]}
