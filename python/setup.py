import os
import re

from setuptools import setup

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.environ.get("VMM_SOURCE_DIR", os.path.dirname(HERE))


def version():
    """The C library's version (include/vmm/version.h): the package is the same sources."""
    path = os.path.join(ROOT, "include", "vmm", "version.h")
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        raise SystemExit("vmm: the C sources are not at %s (build from the repository: pip install ./python, "
                         "or set VMM_SOURCE_DIR)" % ROOT)
    return ".".join(re.search(r"#define VMM_VERSION_%s (\d+)" % k, text).group(1) for k in ("MAJOR", "MINOR", "PATCH"))


setup(version=version(), cffi_modules=["vmm_build.py:ffibuilder"])
