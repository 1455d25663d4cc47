from setuptools import setup

setup(cffi_modules=["vmm_build.py:ffibuilder"])
