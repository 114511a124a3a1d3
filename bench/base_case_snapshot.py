"""One flowing frame of the base case, small enough to commit.

    nice -n 19 python bench/base_case_snapshot.py data/processed/snapshots/base_case_flowing.npz

Runs ``data/configs/base_case.toml`` (elongated pentagons, elliptic factor 1.5, mu_pw = 0.8,
29 degrees, H = 30 d) in a shorter cell and for a shorter time, so that it costs minutes: a
periodic length of :data:`LENGTH` d instead of 40 d, the campaigns' solver (plain Gauss-Seidel,
tolerance 1e-3), :data:`SETTLE` s of deposition and :data:`FLOW` s of flow after the tilt. Its
last snapshot, a bed flowing and still accelerating, is written with
`granular_slip.io.snapshot.write_snapshot` (the configuration run and its provenance inside).
"""
import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from granular_slip.chute_run import run_chute
from granular_slip.config import RunConfig
from granular_slip.io.runfile import collect_provenance, load_run
from granular_slip.io.snapshot import write_snapshot
from granular_slip.presets import CAMPAIGN_SOLVER

ROOT = Path(__file__).resolve().parents[1]
BASE_CASE = ROOT / "data" / "configs" / "base_case.toml"
#: Periodic length of the cell / d (the base case: 40).
LENGTH = 10.0
#: Deposition before the tilt [s].
SETTLE = 0.5
#: Flow after the tilt [s].
FLOW = 1.0


def snapshot_config():
    """The base case in the cell and for the time of this snapshot (a RunConfig)."""
    data = RunConfig.from_toml(BASE_CASE).to_dict()
    data["chute"]["length"] = LENGTH
    data["solver"].update(CAMPAIGN_SOLVER)
    data["run"].update(duration=FLOW, settle_duration=SETTLE, averaging_window=0.1, sampling_interval=0.01,
                       snapshot_interval=0.1)
    return RunConfig.from_dict(data)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output", type=Path, help="the .npz to write")
    args = parser.parse_args(argv)
    config = snapshot_config()
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as scratch:
        run_file = Path(scratch) / "run.h5"
        run_chute(config, run_file, progress=None)
        run = load_run(run_file)
    frame = run.frames[-1]
    scale = math.sqrt(config.chute.gravity * float(np.mean(frame.diameters)))
    for each in run.frames:
        print(f"t = {each.time:.2f} s: <v_x> / sqrt(g d) = {np.mean(each.velocities[:, 0]) / scale:.3f}")
    provenance = collect_provenance(seed=config.run.seed, wall_time_s=time.perf_counter() - started)
    provenance["command"] = "python bench/base_case_snapshot.py " + " ".join(argv or sys.argv[1:])
    args.output.parent.mkdir(parents=True, exist_ok=True)
    write_snapshot(args.output, frame, config_toml=config.to_toml(), provenance=provenance)
    print(f"{args.output}: t = {frame.time:.3f} s, {frame.n_bodies} bodies, {frame.n_contacts} contacts, "
          f"<v_x> / sqrt(g d) = {np.mean(frame.velocities[:, 0]) / scale:.3f}, "
          f"{args.output.stat().st_size / 1024:.0f} KiB, {provenance['wall_time_s']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
