# Two levels of two faults, for the tests: arl benchmark sweep=smoke env=site_small ...
name: smoke
doc: downtime 0 and 20%, communication dropout 0 and 0.5
axes:
  downtime: {field: downtime_fraction, values: [0.0, 0.2]}
  comm_dropout: {field: comm_dropout, values: [0.0, 0.5]}
