"""Table 1 over training seeds (``arl/table1.py``): every method of some benchmark folders, each
learned method from one folder per training seed.

    python benchmarks/table1.py --learned iql DIR_SEED0 DIR_SEED1 DIR_SEED2 [--learned vdn DIR ...] \
        [--title TEXT] --output results/table1/site10x100-none
    python benchmarks/table1.py --learned iql DIR ... --learned iql+rivals=iql DIR ... --output OUT   # LABEL=METHOD
"""

from __future__ import annotations

import argparse
from pathlib import Path

from arl.table1 import write_table1


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--learned", nargs="+", action="append", required=True, metavar=("METHOD", "DIR"),
                        help="a learned method (or LABEL=METHOD) and its benchmark folders, one per training seed")
    parser.add_argument("--title", default="Table 1")
    parser.add_argument("--output", type=Path, required=True)
    args = parser.parse_args()
    bad = [group[0] for group in args.learned if len(group) < 2]
    if bad:
        parser.error(f"--learned {bad[0]}: give the method and at least one folder")
    learned = {group[0]: [Path(p) for p in group[1:]] for group in args.learned}
    print(write_table1(args.output, learned, args.title))
    print(f"wrote table1.md, table1.csv and table1.png to {args.output}")


if __name__ == "__main__":
    main()
