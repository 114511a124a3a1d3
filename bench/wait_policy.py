"""The two-thread sweep under each OpenMP wait policy, on free cores and beside busy processes.

The OpenMP runtime reads ``OMP_WAIT_POLICY`` once, when it loads, so each policy runs in its own
process: ``paired.py`` (one thread against two, in alternating bursts from one flowing state) is
started ``--rounds`` times per policy, the policies alternating, with ``--busy`` processes that
only spin beside it (0: the machine as it is). Prints one JSON record per variant and run, with
the policy and the number of busy processes.

    python bench/wait_policy.py --size 407 --rounds 3 --busy 0
    python bench/wait_policy.py --size 407 --rounds 1 --busy 2 --steps 3 --bursts 2
"""
import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SPIN = "while True: pass"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=407, help="grains of the benchmark chute")
    parser.add_argument("--rounds", type=int, default=3, help="paired.py runs per policy")
    parser.add_argument("--busy", type=int, default=0, help="spinning processes beside the measurement")
    parser.add_argument("--steps", type=int, default=10, help="steps per variant and burst")
    parser.add_argument("--bursts", type=int, default=6, help="bursts per paired.py run")
    parser.add_argument("--policies", nargs="+", default=["active", "passive"], choices=["active", "passive"])
    parser.add_argument("--variants", nargs="+", default=["anderson_3_period_2", "anderson_3_period_2_threads_2"])
    args = parser.parse_args(argv)
    busy = [subprocess.Popen([sys.executable, "-c", SPIN]) for _ in range(args.busy)]
    try:
        for _ in range(args.rounds):
            for policy in args.policies:
                out = subprocess.run([sys.executable, str(HERE / "paired.py"), "--size", str(args.size),
                                      "--steps", str(args.steps), "--bursts", str(args.bursts),
                                      "--variants", *args.variants],
                                     env={**os.environ, "OMP_WAIT_POLICY": policy}, cwd=HERE,
                                     capture_output=True, text=True, check=True).stdout
                for line in out.splitlines():
                    print(json.dumps({"policy": policy, "busy": args.busy, **json.loads(line)}), flush=True)
    finally:
        for process in busy:
            process.kill()


if __name__ == "__main__":
    main()
