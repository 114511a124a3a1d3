"""Make every figure of the letter: run each figure script in its own process, in order.

    python figures/make_all.py

Exits non-zero if any script fails (after trying all of them). The preset
comes from GRANULAR_SLIP_PRESET (see paths.py), passed on to the scripts.
"""
import subprocess
import sys
import time

import paths


def main():
    failed = []
    started = time.perf_counter()
    for script in paths.FIGURE_SCRIPTS:
        began = time.perf_counter()
        result = subprocess.run([sys.executable, str(paths.FIGURES / script)], cwd=paths.ROOT)
        print(f"{script}: exit {result.returncode} in {time.perf_counter() - began:.1f} s", flush=True)
        if result.returncode != 0:
            failed.append(script)
    print(f"figures for preset '{paths.preset()}' in {time.perf_counter() - started:.1f} s"
          + (f"; FAILED: {', '.join(failed)}" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
