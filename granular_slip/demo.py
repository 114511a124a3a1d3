"""``make demo``: a small chute run end to end, through the code of the command line.

Runs ``data/configs/demo.toml`` into ``demo_out/run.h5``, exports its snapshots
for ParaView to ``demo_out/vtk/``, draws ``demo_out/snapshot.png`` (the last
frame) and ``demo_out/profiles.png``, and prints the summary, the speed and how
to open the files. About 20 s on one core.

Usage::

    python -m granular_slip.demo [-o DIR]
"""
import argparse
import sys
from pathlib import Path

from granular_slip.cli import export_run, guarded, run_config
from granular_slip.io.vtk import PVD_NAME, render_png
from granular_slip.profile_figure import write_profiles_figure
from granular_slip.report import format_report, run_report

#: The configuration of the demo, in the repository's data/configs/ beside the package.
DEMO_CONFIG = Path(__file__).resolve().parent.parent / "data" / "configs" / "demo.toml"


def run_demo(directory):
    """Run the demo into ``directory`` and print what was made.

    Parameters
    ----------
    directory : pathlib.Path
        Created if missing; its earlier demo files are replaced.
    """
    directory.mkdir(parents=True, exist_ok=True)
    run = run_config(DEMO_CONFIG, directory / "run.h5", resume=False, progress=None)
    report = run_report(run)
    print(format_report(report))
    vtk_directory = directory / "vtk"
    export_run(run, vtk_directory, png=False)
    render_png(run.frames[-1], directory / "snapshot.png")
    write_profiles_figure(run, directory / "profiles.png")
    print(f"\n{report['steps']} steps in {report['wall_seconds']:.1f} s: "
          f"{report['steps_per_second']:.0f} steps/s with {report['n_bodies']} bodies\n")
    print(f"run file         {directory / 'run.h5'}   (granular-slip summary {directory / 'run.h5'})")
    print(f"VTK series       {vtk_directory / PVD_NAME}   ({len(run.frames)} frames)")
    print(f"last frame       {directory / 'snapshot.png'}")
    print(f"profiles         {directory / 'profiles.png'}")
    print(f"\nIn ParaView: File > Open {vtk_directory / PVD_NAME}, Apply; colour the polygons (part 0)\n"
          "by 'speed' or 'omega' and press Play; part 1 is the base, part 2 the contacts\n"
          "(colour by 'normal_force'). Or from a shell: paraview " + str(vtk_directory / PVD_NAME))


def main(argv=None):
    """Entry point of ``python -m granular_slip.demo``; returns the exit code."""
    parser = argparse.ArgumentParser(prog="python -m granular_slip.demo", description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, default=Path("demo_out"), metavar="DIR",
                        help="output directory (default: demo_out)")
    args = parser.parse_args(argv)
    return guarded(run_demo, args.output)


if __name__ == "__main__":
    sys.exit(main())
