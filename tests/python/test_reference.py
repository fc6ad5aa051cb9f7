"""Independent extended-precision reference for the design study.

Everything is recomputed here in mpmath at 120 digits from PDE (1): the roots of
cos(bL) cosh(bL) = -1, the textbook mode shapes (their cancellation is harmless at
this precision), the modal mass by quadrature, the Markov parameters and a plain SVD.
The CLI's sigma_min must agree to 1e-6 for N = 3..8 (the foundation issue), and at N = 10
where the CLI switches from double-double to 4-component expansions.
"""
import json
import os
import subprocess

import mpmath as mp
import pytest

BIN = os.environ.get("DYNFTS_BIN", "target/release/dynfts")
mp.mp.dps = 160


@pytest.fixture(autouse=True)
def precision():
    """160 digits in every test here, whatever another module on the same worker set."""
    with mp.workdps(160):
        yield


def roots(n):
    out = []
    for k in range(1, n + 1):
        guess = mp.mpf("1.875") if k == 1 else (2 * k - 1) * mp.pi / 2
        out.append(mp.findroot(lambda x: mp.cos(x) * mp.cosh(x) + 1, guess))
    return out


def markov(n, h, length, ei, m, xi, c):
    terms = []
    for big_b in roots(n):
        b = big_b / length
        s = (mp.cosh(big_b) + mp.cos(big_b)) / (mp.sinh(big_b) + mp.sin(big_b))
        y = lambda x: mp.cosh(b * x) - mp.cos(b * x) - s * (mp.sinh(b * x) - mp.sin(b * x))
        y2 = lambda x: b**2 * (mp.cosh(b * x) + mp.cos(b * x) - s * (mp.sinh(b * x) + mp.sin(b * x)))
        modal_mass = m * mp.quad(lambda x: y(x) ** 2, [0, length / 2, length])
        omega = mp.sqrt(ei / m) * b**2
        terms.append((c * y2(h) * y(length) / modal_mass, omega, xi * omega / ei))
    count = 4 * n - 1
    hk = [mp.mpf(0)] * count
    for r, w, z in terms:
        g = [mp.mpf(0), mp.mpf(1)]
        while len(g) < count:
            g.append(-2 * z * w * g[-1] - w**2 * g[-2])
        for k in range(count):
            hk[k] += r * g[k]
    return hk


def sigma_min_reference(n, h, length=1, ei=1, m=1, xi=mp.mpf("0.001"), c=1):
    hk = markov(n, mp.mpf(h), mp.mpf(length), mp.mpf(ei), mp.mpf(m), mp.mpf(xi), mp.mpf(c))
    mat = mp.matrix([[hk[i - j] if i >= j else 0 for j in range(2 * n)] for i in range(4 * n - 1)])
    sv = mp.svd_r(mat, compute_uv=False)
    return min(sv[i] for i in range(len(sv)))


def design_json(*args):
    out = subprocess.run([BIN, "design", "--json", *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 8])
def test_sigma_min_matches_mpmath_on_the_unit_beam(n):
    hs = ["0.3", "0.5", "0.75"]
    got = design_json("--beam", "unit", "--modes", str(n), "--h", *hs)
    for h, point in zip(hs, got["points"]):
        ref = sigma_min_reference(n, h)
        rel = abs(point["sigma_min"] - float(ref)) / float(ref)
        assert rel < 1e-6, f"N={n} h={h}: {point['sigma_min']} vs {mp.nstr(ref, 15)}"


def test_sigma_min_matches_mpmath_past_double_double():
    got = design_json("--beam", "unit", "--modes", "10", "--h", "0.4")
    ref = sigma_min_reference(10, "0.4")
    assert abs(got["points"][0]["sigma_min"] - float(ref)) / float(ref) < 1e-6


def test_sigma_min_matches_mpmath_on_the_steel_beam():
    # Steel: 20 mm x 2 mm strip, E = 200 GPa, rho = 7850 kg/m^3, zeta_1 = 0.5 %.
    ei = mp.mpf(200e9) * mp.mpf("0.02") * mp.mpf("0.002") ** 3 / 12
    m = mp.mpf(7850) * mp.mpf("0.02") * mp.mpf("0.002")
    w1 = (roots(1)[0] / mp.mpf("0.2")) ** 2 * mp.sqrt(ei / m)
    xi = mp.mpf("0.005") * ei / w1
    got = design_json("--beam", "steel", "--modes", "4", "--h", "0.1")
    ref = sigma_min_reference(4, "0.1", mp.mpf("0.2"), ei, m, xi, mp.mpf("0.001"))
    assert abs(got["points"][0]["sigma_min"] - float(ref)) / float(ref) < 1e-6


def test_first_five_roots():
    expected = [1.87510406871196, 4.69409113297417, 7.85475743823761, 10.9955407348755, 14.1371683910465]
    for r, e in zip(roots(5), expected):
        assert abs(float(r) - e) < 1e-12
