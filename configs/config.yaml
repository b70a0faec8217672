# Composed by `arl evaluate | benchmark | render`. Override any value as key=value, e.g.
#   arl evaluate algo=planner env=site_small failures=downtime20 eval.episodes=5 output=runs/x
defaults:
  - env: site10x100
  - algo: ptq
  - failures: none
  - structure: null
  - reward: hierarchical  # used by training (reward transforms); evaluation reports TCT/EC/SR
  - _self_
  - override hydra/job_logging: disabled
  - override hydra/hydra_logging: disabled

# structure=NAME replaces the scenario's structure with a shipped one (configs/structure/);
# structure=path/to/file.yaml (any path with a / or ending in .yaml) loads a file of your own.
structure_file: null
algos: [ptq, planner, auction, greedy, random]  # the methods `arl benchmark` compares
eval:
  episodes: 20  # episodes per method; every method gets the same episode seeds
  seed: 0  # the episode seeds derive from it
  progress: true  # show a progress bar over episodes
output: null  # output folder (render: GIF path); null picks one under outputs/
overwrite: false  # allow writing into an existing, non-empty output folder (or over a GIF)

hydra:
  run: {dir: .}
  sweep: {dir: ., subdir: .}
  output_subdir: null
  job: {chdir: false}
