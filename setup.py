"""Build the optional C kernel of the keys search (everything else is in pyproject.toml).

``ltlreact.planner.methods.keys._ckeys`` is plain C against the CPython C API
(no numpy, no Cython). It is optional: without a C compiler the build of the
extension fails, a warning says so, and the install goes on; the keys search
then runs in plain Python and numba (docs/install.md). Set
``LTLREACT_REQUIRE_CKEYS=1`` to make a failed build an error instead.
"""

from __future__ import annotations

import os
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

_REQUIRED = os.environ.get("LTLREACT_REQUIRE_CKEYS", "") not in ("", "0")


class OptionalBuildExt(build_ext):
    """Build the extension, or warn and go on when it cannot be built."""

    def run(self) -> None:
        try:
            super().run()
        except Exception as exc:   # no compiler at all (distutils' platform errors)
            self._skipped(exc)

    def build_extension(self, ext: Extension) -> None:
        try:
            super().build_extension(ext)
        except Exception as exc:   # the compiler failed on this extension
            self._skipped(exc, ext.name)

    def _skipped(self, exc: Exception, name: str = "the C extensions") -> None:
        if _REQUIRED:
            raise exc
        print(f"warning: could not build {name} ({exc}); ltlreact's keys search will run in "
              "plain Python and numba instead (docs/install.md)", file=sys.stderr)


_FLAGS = [] if sys.platform == "win32" else ["-O2", "-std=c99", "-Wall", "-Wextra"]

setup(
    ext_modules=[Extension("ltlreact.planner.methods.keys._ckeys",
                           ["ltlreact/planner/methods/keys/_ckeys.c"],
                           extra_compile_args=_FLAGS, optional=True)],
    cmdclass={"build_ext": OptionalBuildExt},
)
