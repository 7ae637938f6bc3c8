# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Run the benchmark tables (``make bench``): accuracy and speed beside the papers' figures.

Each section ``<name>`` is the module ``bench_<name>.py`` in this folder (the prefix keeps
them from shadowing stdlib modules such as ``array`` on ``sys.path``) with a ``main()`` that
prints its tables. The output
is also written to ``bench_out/latest.txt`` so the README can quote it. The soak test runs only
when asked (``--only soak`` or ``make soak``): it takes over 20 minutes.
"""

import argparse
import contextlib
import importlib
import io
from pathlib import Path
import sys
import time
import traceback

SECTIONS = ('quadrant', 'array', 'psd', 'node_latency', 'bag', 'fleet', 'calibration', 'models',
            'gap', 'tracking', 'foreign', 'fusion')
OPTIONAL = ('soak',)


class _Tee(io.TextIOBase):
    """Write to several streams at once (console and the results file)."""

    def __init__(self, *streams: io.TextIOBase) -> None:
        self._streams = streams

    def write(self, s: str) -> int:
        for st in self._streams:
            st.write(s)
            st.flush()
        return len(s)


def main() -> int:
    """Run the selected sections; return non-zero if any section raised."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--only', nargs='+', choices=SECTIONS + OPTIONAL,
                        help='sections to run (default: all but soak)')
    parser.add_argument('--out', default='bench_out/latest.txt', help='results file')
    args = parser.parse_args()
    sections = args.only or SECTIONS
    here = Path(__file__).resolve().parent
    sys.path.insert(0, str(here))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    failed = []
    with open(out, 'w', encoding='utf-8') as fh, contextlib.redirect_stdout(_Tee(sys.stdout, fh)):
        print(f'# sun_sensor_ros benchmarks, {time.strftime("%Y-%m-%d %H:%M:%S")}')
        for name in sections:
            print(f'\n## {name}\n')
            t0 = time.perf_counter()
            try:
                importlib.import_module(f'bench_{name}').main()
            except Exception:  # a failing section must not hide the others
                failed.append(name)
                traceback.print_exc(file=sys.stdout)
            print(f'\n({name}: {time.perf_counter() - t0:.1f} s)')
        if failed:
            print(f'\nFAILED sections: {", ".join(failed)}')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
