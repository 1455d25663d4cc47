"""cffi API-mode build of vmm._vmm: the repository's core (src/*.c) and host (src/host/*.c)
sources compiled with -fPIC into one extension; the declarations are vmm/_cdef.h."""
import glob
import os

from cffi import FFI

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.environ.get("VMM_SOURCE_DIR", os.path.dirname(HERE))
if not os.path.isfile(os.path.join(ROOT, "include", "vmm", "config.h")):
    raise SystemExit("vmm: the C sources are not at %s (build from the repository: pip install ./python, "
                     "or set VMM_SOURCE_DIR)" % ROOT)

# bridge.c is the LCM bridge (generated message types, liblcm): not part of the package
SKIP = {"bridge.c"}
SOURCES = sorted(glob.glob(os.path.join(ROOT, "src", "*.c"))) + sorted(
    p for p in glob.glob(os.path.join(ROOT, "src", "host", "*.c")) if os.path.basename(p) not in SKIP)

# build_ext relinks the extension only when one of its sources or depends is newer than it: the
# C sources and every header they include, so that a change of the C tree reaches an existing
# python/build (the objects are compiled outside build_ext, which does not see them)
DEPENDS = SOURCES + sorted(glob.glob(os.path.join(ROOT, "include", "vmm", "**", "*.h"), recursive=True) +
                           glob.glob(os.path.join(ROOT, "src", "**", "*.h"), recursive=True))

GLUE = r"""
#include <stdio.h>
#include <stdint.h>
#include "vmm/status.h"
#include "vmm/model.h"
#include "vmm/brix.h"
#include "vmm/system.h"
#include "vmm/host/err.h"
#include "vmm/host/io.h"
#include "vmm/host/run.h"
#include "vmm/host/filter.h"
#include "vmm/host/identify.h"
#include "vmm/host/partial.h"
#include "vmm/host/sim.h"
#include "vmm/host/manoeuvre.h"
#include "vmm/host/metrics.h"
#include "vmm/host/montecarlo.h"
#include "vmm/host/version.h"
/* vmm_filter_run with the ship model's dynamics (vmm_system_f) */
static int vmm_py_filter_run(vmm_filter_result *res, const double *t, const double *z,
                             const vmm_controls *c, size_t n, const vmm_system *sys,
                             const vmm_filter_settings *s, vmm_err *err)
{
    return vmm_filter_run(res, t, z, c, n, vmm_system_f, sys, s, err);
}
"""

# an undeclared function (a cdef whose header GLUE lacks) would be called as returning int: an error
CFLAGS = ["-std=c99", "-O2", "-fPIC", "-Wno-unused-function", "-Wno-format-truncation",
          "-Werror=implicit-function-declaration"]
INCLUDES = [os.path.join(ROOT, "include"), "/usr/include/suitesparse"]
MACROS = [("_POSIX_C_SOURCE", "200809L"), ("_DEFAULT_SOURCE", None)]


def c_objects():
    """The repository's C sources compiled with -fPIC into python/build/cobj (linked into the
    extension as objects: setuptools refuses sources outside this folder)."""
    from setuptools._distutils.ccompiler import new_compiler
    from setuptools._distutils.sysconfig import customize_compiler
    cc = new_compiler()
    customize_compiler(cc)
    out = os.path.join(HERE, "build", "cobj")
    return cc.compile(SOURCES, output_dir=out, macros=MACROS, include_dirs=INCLUDES, extra_postargs=CFLAGS)


ffibuilder = FFI()
with open(os.path.join(HERE, "vmm", "_cdef.h")) as f:
    ffibuilder.cdef(f.read())
ffibuilder.set_source(
    "vmm._vmm",
    GLUE,
    extra_objects=c_objects(),
    depends=DEPENDS,
    include_dirs=INCLUDES,
    define_macros=MACROS,
    extra_compile_args=CFLAGS,
    libraries=["sundials_cvode", "sundials_nvecserial", "sundials_sunmatrixdense",
               "sundials_sunlinsoldense", "cholmod", "suitesparseconfig", "m"],
)

if __name__ == "__main__":
    ffibuilder.compile(verbose=True)
