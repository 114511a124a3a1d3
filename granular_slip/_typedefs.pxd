# The one home of the numeric types shared by every Cython kernel.
from libc.stdint cimport int32_t, int64_t

ctypedef double float64_t
ctypedef Py_ssize_t intp_t
