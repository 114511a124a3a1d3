"""The flowing base case as VTK for ParaView: data/processed/snapshots/base_case_flowing.npz.

Writes figures/out/vtk/base_case_flowing/ with granular_slip.io.vtk.export_vtk:
``frame_000000.vtu`` (one polygon cell per grain: velocity, speed, omega, id,
diameter), ``base_000000.vtu`` (the base), ``contacts_000000.vtu`` (one line per
contact: normal_force, tangential_force = impulses / dt) and ``run.pvd``, which
opens the three together. The snapshot is made by bench/base_case_snapshot.py
(see data/README.md); without it the script says so and writes nothing.
"""
import sys

import paths
import vtk_out
from granular_slip.io.snapshot import read_snapshot

STEM = "base_case_flowing"


def main():
    if not paths.SNAPSHOT.exists():
        print(f"{STEM}: no snapshot ({paths.SNAPSHOT.relative_to(paths.ROOT)} is missing): run "
              "bench/base_case_snapshot.py first; nothing written")
        return 0
    frame, _, _ = read_snapshot(paths.SNAPSHOT)
    vtk_out.snapshot_series(paths.VTK_OUT / STEM, frame)
    return 0


if __name__ == "__main__":
    sys.exit(main())
