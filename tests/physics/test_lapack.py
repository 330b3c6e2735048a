"""vbi_ros.physics._lapack: scipy's LAPACK wrappers loaded without ``scipy.linalg``'s package
import are scipy.linalg.lapack's own functions (same object, same bits)."""
from __future__ import annotations

import numpy as np
from fresh_python import run_python

from vbi_ros.physics import _lapack


def test_dgesv_is_scipys_and_solves():
    from scipy.linalg import lapack
    assert _lapack.flapack().dgesv is lapack.dgesv
    rng = np.random.default_rng(3)
    a = rng.standard_normal((7, 7)) + 7 * np.eye(7)
    b = rng.standard_normal(7)
    ours = _lapack.dgesv(np.array(a, order="F"), b, overwrite_a=1)
    theirs = lapack.dgesv(np.array(a, order="F"), b, overwrite_a=1)
    assert ours[3] == theirs[3] == 0
    for x, y in zip(ours[:3], theirs[:3]):
        assert np.array_equal(x, y)
    np.testing.assert_allclose(a @ ours[2], b, rtol=0, atol=1e-13)


def test_loading_it_does_not_import_scipy_linalg():
    code = ("import sys\n"
            "from vbi_ros.physics import _lapack\n"
            "lu, piv, x, info = _lapack.dgesv([[2.0, 1.0], [1.0, 3.0]], [3.0, 4.0])\n"
            "assert info == 0 and abs(x[0] - 1) < 1e-15 and abs(x[1] - 1) < 1e-15, x\n"
            "print('scipy.linalg' in sys.modules)\n")
    assert run_python(code, timeout=120).strip() == "False"
