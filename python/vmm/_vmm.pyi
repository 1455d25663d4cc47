"""Type stub of the cffi extension vmm._vmm (built by vmm_build.py from vmm/_cdef.h): the FFI
object and the library of C functions, typed dynamically."""
from typing import Any

ffi: Any
lib: Any
