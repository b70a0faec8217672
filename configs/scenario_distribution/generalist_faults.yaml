# The training distribution of the fault-trained generalist (issue 11 §2: agents trained with
# randomized faults): the generalist's structures and features, and at every reset each fault drawn
# on its own from the levels below. The robustness sweep (configs/sweep/robustness.yaml) tests
# every level of each fault on scenarios and seeds this distribution never draws.
name: generalist_faults
extends: generalist
choose:
  faults.downtime_fraction: [0.0, 0.1, 0.2, 0.3]
  faults.permanent_fraction: [0.0, 0.1]
  faults.comm_dropout: [0.0, 0.1, 0.25]
  faults.sensor_noise: [0.0, 0.1, 0.2]
