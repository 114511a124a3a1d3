"""Build the Cython kernels of granular_slip.

Every ``granular_slip/**/_*.pyx`` file becomes one extension module. Compiler
directives are set here once; ``GRANULAR_SLIP_DEBUG=1`` turns bounds checking,
negative indexing and division checks back on for debugging. The kernels are built with OpenMP
(the solver's two-thread sweep).
"""
import os
from pathlib import Path

import numpy as np
from Cython.Build import cythonize
from setuptools import Extension, setup

DEBUG = os.environ.get("GRANULAR_SLIP_DEBUG", "0") == "1"

DIRECTIVES = {
    "language_level": 3,
    "boundscheck": DEBUG,
    "wraparound": DEBUG,
    "cdivision": not DEBUG,
    "initializedcheck": DEBUG,
    "nonecheck": DEBUG,
}


def _extensions():
    extensions = []
    for pyx in sorted(Path("granular_slip").rglob("_*.pyx")):
        module = ".".join(pyx.with_suffix("").parts)
        extensions.append(
            Extension(
                module,
                [str(pyx)],
                include_dirs=[np.get_include()],
                define_macros=[("NPY_NO_DEPRECATED_API", "NPY_1_7_API_VERSION")],
                extra_compile_args=(["-O3"] if not DEBUG else ["-O0", "-g"]) + ["-fopenmp"],
                extra_link_args=["-fopenmp"],
            )
        )
    return extensions


setup(ext_modules=cythonize(_extensions(), compiler_directives=DIRECTIVES))
