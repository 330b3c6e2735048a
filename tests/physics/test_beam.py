"""Beam pieces, section properties, supports and input validation."""
import math

import numpy as np
import pytest

from vbi_ros.physics.beam import Beam, HaunchPiece, Support, TabulatedPiece, UniformPiece
from vbi_ros.physics.crack import Crack, flexibility


def test_rectangular_piece_properties():
    p = UniformPiece.rectangular(10.0, 2.1e11, 7860.0, 0.5, 1.0)
    assert p.EI_value == pytest.approx(2.1e11 * 0.5 / 12, rel=1e-15)
    assert p.mass_value == pytest.approx(7860 * 0.5, rel=1e-15)
    assert float(p.c_bottom(3.0)) == 0.5


def test_haunch_is_the_paper_parabola():
    p = HaunchPiece(35.0, 3e10, 2400.0, 7.5, 2.0, 4.5)
    xi = np.linspace(0, 35, 11)
    h = p.height(xi)
    assert h[0] == pytest.approx(2.0, rel=1e-15) and h[-1] == pytest.approx(4.5, rel=1e-14)
    # sqrt(h) is linear in x (h = h0 (1 + beta x)^2), so its second difference vanishes
    np.testing.assert_allclose(np.diff(np.sqrt(h), 2), 0.0, atol=1e-14)
    np.testing.assert_allclose(p.EI(xi), 3e10 * 7.5 * h**3 / 12, rtol=1e-13)
    np.testing.assert_allclose(p.mass(xi), 2400 * 7.5 * h, rtol=1e-13)
    d = 1e-4  # central difference error ~ d^2 EI'''/6 ~ 1e-9 relative
    np.testing.assert_allclose(p.dEI(xi[1:-1]), (p.EI(xi[1:-1] + d) - p.EI(xi[1:-1] - d)) / (2 * d),
                               rtol=1e-7)


def test_tabulated_piece_interpolates_linearly():
    p = TabulatedPiece((0.0, 4.0, 10.0), (1.0, 2.0, 2.0), (0.5, 0.5, 1.0), 3e10, 2400.0)
    assert p.length == 10.0
    assert float(p.height(2.0)) == pytest.approx(1.5)
    assert float(p.EI(7.0)) == pytest.approx(3e10 * 0.75 * 8 / 12)
    d = 1e-5
    assert float(p.dEI(1.0)) == pytest.approx(float(p.EI(1.0 + d) - p.EI(1.0 - d)) / (2 * d),
                                              rel=1e-7)
    np.testing.assert_array_equal(p.knots(), [4.0])
    with pytest.raises(ValueError, match="xi must be strictly increasing"):
        TabulatedPiece((0.0, 0.0), (1.0, 1.0), (1.0, 1.0), 1e9, 1e3)


def test_beam_section_lookup_and_cracks_use_local_height():
    pieces = [HaunchPiece(35.0, 3e10, 2400.0, 7.5, 2.0, 4.5),
              HaunchPiece(25.0, 3e10, 2400.0, 7.5, 4.5, 2.0)]
    beam = Beam(pieces, [0.0, 35.0, 60.0], [Crack(50.0, depth=0.5), Crack(30.0, depth=0.5)])
    assert beam.length == 60.0 and beam.supports == (0.0, 35.0, 60.0)
    assert [c.x for c in beam.cracks] == [30.0, 50.0]          # sorted
    h30 = float(pieces[0].height(30.0))
    assert beam.height(30.0) == pytest.approx(h30)
    assert beam.cracks[0].flexibility == pytest.approx(flexibility(0.5, h30), rel=1e-14)
    assert beam.c_bottom(50.0) == pytest.approx(0.5 * float(pieces[1].height(15.0)))
    assert beam.mass(35.0) == pytest.approx(2400 * 7.5 * 4.5)  # continuous at the pier
    with pytest.raises(ValueError, match="on the beam"):
        beam.EI(61.0)


def test_given_flexibility_is_kept_and_checked():
    b = Beam.simply_supported(10.0, 1e8, 100.0, height=1.0,
                              cracks=[Crack(3.0, flexibility=0.4)])
    assert b.cracks[0].flexibility == 0.4 and b.cracks[0].depth is None
    ok = Beam.simply_supported(10.0, 1e8, 100.0, height=1.0,
                               cracks=[Crack(3.0, depth=0.5, flexibility=flexibility(0.5, 1.0))])
    assert ok.cracks[0].depth == 0.5
    with pytest.raises(ValueError, match="disagrees"):
        Beam.simply_supported(10.0, 1e8, 100.0, height=1.0,
                              cracks=[Crack(3.0, depth=0.5, flexibility=0.1)])


@pytest.mark.parametrize("cracks,msg", [
    ([Crack(-1.0, depth=0.1)], r"-1 m is not inside the bridge \(0 < x < 10 m\)"),
    ([Crack(10.0, depth=0.1)], "not inside the bridge"),
    ([Crack(12.0, depth=0.1)], "not inside the bridge"),
    ([Crack(5.0, depth=0.1)], "5 m is on the support at x = 5 m"),
    ([Crack(3.0, depth=0.1), Crack(3.0, depth=0.2)], "3 m duplicates the crack at x = 3 m"),
    ([Crack(3.0, depth=1.0)], "depth 1 m must be < the section height 1 m"),
    ([Crack(3.0, depth=1.5)], "depth 1.5 m must be < the section height 1 m"),
])
def test_bad_cracks_are_rejected(cracks, msg):
    with pytest.raises(ValueError, match=msg):
        Beam([UniformPiece(10.0, 1e8, 100.0, section_height=1.0)], [0.0, 5.0, 10.0], cracks)


def test_crack_depth_needs_a_height_and_no_step_in_EI():
    with pytest.raises(ValueError, match="height there is unknown"):
        Beam.simply_supported(10.0, 1e8, 100.0, cracks=[Crack(3.0, depth=0.1)])
    stepped = [UniformPiece(5.0, 1e8, 100.0, section_height=1.0),
               UniformPiece(5.0, 2e8, 100.0, section_height=1.0)]
    with pytest.raises(ValueError, match=r"on a section change \(EI 1e\+08 / 2e\+08 N m\^2\)"):
        Beam(stepped, [0.0, 10.0], [Crack(5.0, flexibility=0.1)])


def test_bad_supports_and_arguments():
    p = [UniformPiece(10.0, 1e8, 100.0)]
    with pytest.raises(ValueError, match=r"11 m is outside the bridge \(0 <= x <= 10 m\)"):
        Beam(p, [0.0, 11.0])
    with pytest.raises(ValueError, match="10 m duplicates the support at x = 10 m"):
        Beam(p, [0.0, 10.0, 10.0])
    with pytest.raises(ValueError, match="at least one support"):
        Beam(p, [])
    with pytest.raises(ValueError, match="kind must be one of"):
        Support(0.0, "roller")
    with pytest.raises(ValueError, match="needs k"):
        Support(0.0, "spring")
    with pytest.raises(ValueError, match="only for a 'spring' support, not 'pinned'"):
        Support(0.0, "pinned", k=1e6)
    with pytest.raises(ValueError, match="EI"):
        UniformPiece(10.0, -1.0, 100.0)
    b = Beam(p, [0.0, 10.0])
    with pytest.raises(ValueError, match="method"):
        b.modes(3, method="spline")
    with pytest.raises(ValueError, match="n_modes"):
        b.modes(0)


def test_with_cracks_and_intact_keep_geometry():
    b = Beam.simply_supported(10.0, 1e8, 100.0, height=1.0, cracks=[Crack(3.0, depth=0.2)])
    assert b.intact().cracks == () and b.intact().supports == b.supports
    assert math.isclose(b.with_cracks([Crack(4.0, flexibility=0.1)]).cracks[0].x, 4.0)
    d = b.describe()
    assert d["length"] == 10.0 and d["cracks"][0]["x"] == 3.0 and len(d["supports"]) == 2


def test_crack_just_left_of_an_ei_step_is_refused():
    # within the beam's tolerance (1e-9 L) on either side of the step: the same place
    stepped = [UniformPiece(5.0, 1e8, 100.0, section_height=1.0),
               UniformPiece(5.0, 2e8, 100.0, section_height=1.0)]
    for x in (5.0 - 4e-9, 5.0, 5.0 + 4e-9):
        with pytest.raises(ValueError, match="on a section change"):
            Beam(stepped, [0.0, 10.0], [Crack(x, flexibility=0.1)])
    Beam(stepped, [0.0, 10.0], [Crack(5.0 - 2e-8, flexibility=0.1)])   # beyond it: a crack
