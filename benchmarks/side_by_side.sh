#!/usr/bin/env bash
# Side-by-side throughput of two checkouts, each with its own venv (.venv inside it), run
# alternately: one untimed warm-up each, then 3 timed runs each, of both benchmarks.
#   git worktree add ../base e8f3b8e && (cd ../base && python3 -m venv .venv && \
#     .venv/bin/pip install torch==2.13.0 && .venv/bin/pip install -e ".[dev]")
#   BASE=../base NEW=. OUT=outputs/side_by_side benchmarks/side_by_side.sh
# JSON per run in $OUT: {train,env}-{old,new}-{0..3}.json (0 is the warm-up); the medians and
# ratios are printed at the end (benchmarks/side_by_side_summary.py).
set -u
BASE=$(cd "${BASE:?path of the old checkout}" && pwd)
NEW=$(cd "${NEW:-.}" && pwd)
OUT=$(mkdir -p "${OUT:-outputs/side_by_side}" && cd "${OUT:-outputs/side_by_side}" && pwd)
export WANDB_MODE=disabled WANDB_SILENT=true
run() {  # tree tag bench i
  cd "$1" || exit 1
  if [ "$3" = train ]; then
    .venv/bin/python benchmarks/train_throughput.py --env site10x100 --algo iql --output "$OUT/train-$2-$4.json" > /dev/null 2>&1
  else
    .venv/bin/python benchmarks/env_throughput.py --scenarios site10x100 --batches 64 --seconds 6 --repeats 1 --output "$OUT/env-$2-$4.json" > /dev/null 2>&1
  fi
  echo "$3 $2 $4 rc=$?"
}
for bench in ${BENCHES:-train env}; do
  for i in 0 1 2 3; do
    run "$BASE" old "$bench" "$i"
    run "$NEW" new "$bench" "$i"
  done
done
"$NEW/.venv/bin/python" "$NEW/benchmarks/side_by_side_summary.py" "$OUT"
