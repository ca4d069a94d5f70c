"""Contact-angle hysteresis of one bridge: pendular.capillary.quasi_static_path."""

import math
import subprocess
import sys

import numpy as np
import pytest
from pendular import capillary

R1, R2, V, G = 1e-4, 1.3e-4, 1e-14, 0.073
TR, TA = math.radians(5.0), math.radians(35.0)


def _cycle(d_max, n=10):
    up = np.linspace(0.0, d_max, n + 1)
    return np.concatenate([up, up[-2::-1]])


def _rupture(theta):
    return float(
        capillary.rupture_distance_volume(R1, R2, V, surface_tension=G, contact_angle=theta)
    )


def test_equal_angles_equal_solve_volume():
    theta = math.radians(10.0)
    d = _cycle(0.9 * _rupture(theta))
    p = capillary.quasi_static_path(
        R1, R2, d, volume=V, surface_tension=G, receding_angle=theta, advancing_angle=theta
    )
    ref = capillary.solve_volume(R1, R2, d, V, surface_tension=G, contact_angle=theta)
    assert p.exists.all() and ref.exists.all()
    # Both solve the same equations on the same shots, to the root tolerances (1e-11).
    for a, b in ((p.force, ref.force), (p.volume, ref.volume)):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=0)
    # The suction passes through 0 near contact: compared on its natural scale gamma/R1.
    np.testing.assert_allclose(p.suction, ref.suction, rtol=1e-9, atol=1e-9 * G / R1)
    np.testing.assert_allclose(p.delta1, ref.delta1, rtol=0, atol=1e-9)
    np.testing.assert_allclose(p.delta2, ref.delta2, rtol=0, atol=1e-9)
    assert (p.contact_angle1 == theta).all() and (p.contact_angle2 == theta).all()
    # Reversible: no work over the cycle (relative to the work of the separation half).
    half = p.work[len(d) // 2]
    assert abs(p.work[-1]) < 1e-8 * abs(half)


def test_hysteresis_loop_pinning_range_and_dissipation():
    d = _cycle(0.95 * _rupture(TR), n=16)
    p = capillary.quasi_static_path(
        R1, R2, d, volume=V, surface_tension=G, receding_angle=TR, advancing_angle=TA
    )
    assert p.exists.all()
    for t in (p.contact_angle1, p.contact_angle2):
        assert (t >= TR - 1e-12).all() and (t <= TA + 1e-12).all()
    # Both kinds of line state occur on the loop (pinned while the angle crosses the
    # range, sliding at theta_r on separation and at theta_a on approach).
    assert p.pinned1.any() and (~p.pinned1).any()
    # Consecutive points reached by pinned lines keep the filling angle.
    for pinned, delta in ((p.pinned1, p.delta1), (p.pinned2, p.delta2)):
        both = pinned[1:] & pinned[:-1]
        assert both.any()
        assert np.abs(np.diff(delta)[both]).max() <= 1e-12
    # Sliding lines sit exactly at a limit.
    for pinned, theta in ((p.pinned1, p.contact_angle1), (p.pinned2, p.contact_angle2)):
        s = theta[~pinned]
        assert np.all((s == TR) | (s == TA))
    # The force-distance loop encloses positive work: dissipated by the sliding lines.
    assert p.work[-1] > 0
    # The same loop area by the trapezoid rule of force over distance (second order in
    # the step, here 1/16 of the path: the two agree to a few per cent).
    loop = np.trapezoid(p.force, p.distance)
    assert loop == pytest.approx(p.work[-1], rel=0.1)
    # Approach and separation forces differ at equal distances (the hysteresis loop).
    assert not np.allclose(p.force[:17], p.force[16:][::-1], rtol=1e-3)


def test_work_matches_refined_quadrature():
    # The energy balance against the trapezoid rule on ever finer paths: the difference
    # falls like h^2 (the exact segment-by-segment check is the Rust test).
    dm = 0.9 * _rupture(TR)
    errs = []
    for n in (20, 40, 80):
        d = np.linspace(0.0, dm, n + 1)
        p = capillary.quasi_static_path(
            R1, R2, d, volume=V, surface_tension=G, receding_angle=TR, advancing_angle=TA
        )
        errs.append(abs(np.trapezoid(p.force, p.distance) - p.work[-1]) / p.work[-1])
    # Second order (ratio 1/4 per halving, measured 0.27), slowed a little by the kinks of
    # the force where a line starts to slide.
    assert errs[1] < 0.4 * errs[0] and errs[2] < 0.4 * errs[1] and errs[2] < 1e-3, errs


def test_imposed_suction():
    dm = 0.9 * float(
        capillary.rupture_distance(R1, R1, suction=2000.0, surface_tension=G, contact_angle=TR)
    )
    p = capillary.quasi_static_path(
        R1, R1, _cycle(dm), suction=2000.0, receding_angle=TR, advancing_angle=TA
    )
    assert p.exists.all()
    assert (p.suction == 2000.0).all()
    # The reservoir gives and takes liquid; the lines slide on part of the loop.
    assert p.volume.max() > 1.1 * p.volume.min()
    assert (~p.pinned1).sum() > 2
    assert p.work[-1] > 1e-3 * np.abs(np.diff(p.work)).sum()


def test_rupture_is_final_and_order_of_spheres():
    d = [0.0, 2e-5, 4e-5, 8e-5, 1.6e-4, 4e-5, 0.0]
    p = capillary.quasi_static_path(R1, 2 * R1, d, volume=V, receding_angle=0.0, advancing_angle=TA)
    k = int(np.argmin(p.exists))
    assert not p.exists[k] and k >= 2
    assert not p.exists[k:].any() and (p.force[k:] == 0).all()
    q = capillary.quasi_static_path(2 * R1, R1, d, volume=V, receding_angle=0.0, advancing_angle=TA)
    np.testing.assert_array_equal(p.delta1, q.delta2)
    np.testing.assert_array_equal(p.contact_angle2, q.contact_angle1)
    # force is that of the caller's sphere 1: the other contact line's (Eq. 30), equal at
    # equilibrium to the integration accuracy (1e-7).
    np.testing.assert_allclose(p.force, q.force, rtol=1e-7, atol=0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(receding_angle=0.6, advancing_angle=0.3), "receding_angle"),
        (dict(receding_angle=-0.1, advancing_angle=0.3), "receding_angle"),
        (dict(receding_angle=0.1, advancing_angle=math.pi / 2), "advancing_angle"),
        (dict(receding_angle=0.1, advancing_angle=0.3, initial_angle=0.5), "initial_angle"),
    ],
)
def test_bad_angles(kwargs, name):
    with pytest.raises(ValueError, match=name) as e:
        capillary.quasi_static_path(R1, R2, [0.0, 1e-6], volume=V, **kwargs)
    assert "rad" in str(e.value)


def test_bad_path_and_liquid():
    ok = dict(receding_angle=0.1, advancing_angle=0.3)
    with pytest.raises(ValueError, match=r"distances.*NaN.*index 1"):
        capillary.quasi_static_path(R1, R2, [0.0, float("nan")], volume=V, **ok)
    with pytest.raises(ValueError, match="distances.*>= 0"):
        capillary.quasi_static_path(R1, R2, [-1e-6], volume=V, **ok)
    with pytest.raises(ValueError, match="volume, suction"):
        capillary.quasi_static_path(R1, R2, [0.0], **ok)
    with pytest.raises(ValueError, match="volume, suction"):
        capillary.quasi_static_path(R1, R2, [0.0], volume=V, suction=1.0, **ok)
    with pytest.raises(ValueError, match="volume"):
        capillary.quasi_static_path(R1, R2, [0.0], volume=-1.0, **ok)


def test_cli_bridge_loop(tmp_path):
    png = tmp_path / "loop.png"
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "pendular.cli",
            "bridge",
            "--r1",
            "1e-4",
            "--r2",
            "1.3e-4",
            "--volume",
            "1e-14",
            "--receding-deg",
            "5",
            "--advancing-deg",
            "35",
            "--path",
            "0,3e-5,0",
            "--steps",
            "6",
            "--plot",
            str(png),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    lines = [ln for ln in out.stdout.splitlines() if ln.strip()[:1].isdigit()]
    assert len(lines) == 13
    assert "dissipated" in out.stdout
    assert png.stat().st_size > 1000


def test_solve_pinned_matches_the_path():
    d = np.linspace(0.0, 0.8 * _rupture(TR), 9)
    p = capillary.quasi_static_path(
        R1, R2, d, volume=V, surface_tension=G, receding_angle=TR, advancing_angle=TA
    )
    k = int(np.flatnonzero(p.pinned1 & p.pinned2)[0])
    b = capillary.solve_pinned(
        R1, R2, d[k], volume=V, surface_tension=G, delta1=p.delta1[k], delta2=p.delta2[k]
    )
    assert b.exists and b.pinned1 and b.pinned2
    assert b.delta1 == p.delta1[k] and abs(b.delta2 - p.delta2[k]) <= 1e-12
    assert b.force == pytest.approx(p.force[k], rel=1e-9)
    assert b.contact_angle1 == pytest.approx(p.contact_angle1[k], abs=1e-9)
    # Sliding on sphere 1 at the angle the path found: the same bridge.
    c = capillary.solve_pinned(
        R1, R2, d[k], volume=V, contact_angle1=p.contact_angle1[k], delta2=p.delta2[k]
    )
    assert c.delta1 == pytest.approx(p.delta1[k], abs=1e-9) and not c.pinned1
    with pytest.raises(ValueError, match="delta1, contact_angle1"):
        capillary.solve_pinned(R1, R2, 0.0, volume=V, delta2=0.2)
    with pytest.raises(ValueError, match=r"delta1.*\(0, pi\)"):
        capillary.solve_pinned(R1, R2, 0.0, volume=V, delta1=4.0, delta2=0.2)
    with pytest.raises(ValueError, match="distance"):
        capillary.solve_pinned(R1, R2, -1e-6, volume=V, delta1=0.2, delta2=0.2)
