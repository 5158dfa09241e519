"""Developer entry point of the benchmarks: ``python benchmarks/run.py [--out DIR] [--quick]``.

The same as ``baloco bench``; see benchmarks/README.md and docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from baloco.studies.bench.run import run_bench


def main(argv: list[str] | None = None) -> int:
    """Run the benchmarks and print where the report went."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(Path(__file__).parent / "results"), help="output folder")
    parser.add_argument("--quick", action="store_true", help="few repeats, small K (well under a minute)")
    args = parser.parse_args(argv)
    report = run_bench(args.out, quick=args.quick, progress=lambda text: print(text, file=sys.stderr, flush=True))
    print(f"written {report}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
