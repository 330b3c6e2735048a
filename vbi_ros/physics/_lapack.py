"""scipy's LAPACK wrappers without the import of ``scipy.linalg``.

``scipy.linalg.lapack.dgesv`` is the ``dgesv`` of the extension module
``scipy.linalg._flapack`` (scipy's f2py wrappers of its bundled LAPACK). Importing it by name
first runs ``scipy/linalg/__init__.py``, which pulls in scipy's array-API layer and every
``scipy.linalg`` submodule: 0.3-0.5 s of a start on the test machine, for one linear solve
at t = 0 (the solver's initial accelerations). :func:`flapack` loads the extension module
itself from scipy's installed package (~0.05 s): the same shared library, hence the same
function and the same bits as ``scipy.linalg.lapack`` (tests/physics/test_lapack.py); when
that is not possible (another scipy layout), it imports ``scipy.linalg.lapack`` as usual.
"""
from __future__ import annotations

import sys
from functools import cache

_NAME = "scipy.linalg._flapack"


@cache
def flapack():
    """The module ``scipy.linalg._flapack`` (with ``dgesv``, ``dsytrf``, ...)."""
    mod = sys.modules.get(_NAME)
    if mod is not None:
        return mod
    try:
        import importlib.machinery
        import importlib.util
        import os

        import scipy

        folder = os.path.join(os.path.dirname(scipy.__file__), "linalg")
        finder = importlib.machinery.FileFinder(
            folder, (importlib.machinery.ExtensionFileLoader,
                     importlib.machinery.EXTENSION_SUFFIXES))
        spec = finder.find_spec(_NAME)
        if spec is None or spec.loader is None:
            raise ImportError(_NAME)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        mod.dgesv   # noqa: B018 - the function the solver needs is there
        return mod
    except (ImportError, OSError, AttributeError):   # pragma: no cover - another scipy
        from scipy.linalg import lapack
        return lapack


def dgesv(a, b, overwrite_a: int = 0, overwrite_b: int = 0):
    """``scipy.linalg.lapack.dgesv(a, b, overwrite_a, overwrite_b)``: ``(lu, piv, x, info)``
    of ``a x = b`` by LU with partial pivoting."""
    return flapack().dgesv(a, b, overwrite_a=overwrite_a, overwrite_b=overwrite_b)
