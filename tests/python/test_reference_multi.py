"""Independent extended-precision references for several gauges and loads.

Recomputed here in mpmath from PDE (1), sharing nothing with dynfts but the formulas: the
textbook mode shapes and their slopes (the moment's modal input is the tip slope), the
p x m Markov parameters, the block lower-triangular Toeplitz M (block (i, j) = C A^(i-j) B),
its smallest singular value by a plain SVD at 160 digits; and the invariant zeros that
`dynfts design --evaluate --json` reports, each checked to make the Rosenbrock matrix
[zI - A, -B; C, 0] rank-deficient (a tall system's zeros are common zeros of its rows).
"""
import json
import os
import subprocess

import mpmath as mp
import pytest

from test_reference import roots

BIN = os.environ.get("DYNFTS_BIN", "target/release/dynfts")
mp.mp.dps = 160


@pytest.fixture(autouse=True)
def precision():
    """160 digits in every test here, whatever another module on the same worker set."""
    with mp.workdps(160):
        yield


def modes(n, length, ei, m, xi):
    out = []
    for big_b in roots(n):
        b = big_b / length
        s = (mp.cosh(big_b) + mp.cos(big_b)) / (mp.sinh(big_b) + mp.sin(big_b))
        y = lambda x, b=b, s=s: mp.cosh(b * x) - mp.cos(b * x) - s * (mp.sinh(b * x) - mp.sin(b * x))
        y1 = lambda x, b=b, s=s: b * (mp.sinh(b * x) + mp.sin(b * x) - s * (mp.cosh(b * x) - mp.cos(b * x)))
        y2 = lambda x, b=b, s=s: b**2 * (mp.cosh(b * x) + mp.cos(b * x) - s * (mp.sinh(b * x) + mp.sin(b * x)))
        norm = mp.sqrt(m * mp.quad(lambda x: y(x) ** 2, [0, length / 2, length]))
        omega = mp.sqrt(ei / m) * b**2
        out.append(dict(y=lambda x, y=y, nm=norm: y(x) / nm, y1=lambda x, y1=y1, nm=norm: y1(x) / nm,
                        y2=lambda x, y2=y2, nm=norm: y2(x) / nm, omega=omega, zeta=xi * omega / ei))
    return out


def state_space(n, hs, cs, loads, length=1, ei=1, m=1, xi=mp.mpf("0.001")):
    md = modes(n, mp.mpf(length), mp.mpf(ei), mp.mpf(m), mp.mpf(xi))
    a = mp.zeros(2 * n, 2 * n)
    b = mp.zeros(2 * n, len(loads))
    c = mp.zeros(len(hs), 2 * n)
    for k, mode in enumerate(md):
        a[k, n + k] = 1
        a[n + k, k] = -mode["omega"] ** 2
        a[n + k, n + k] = -2 * mode["zeta"] * mode["omega"]
        for j, load in enumerate(loads):
            b[n + k, j] = mode["y"](mp.mpf(length)) if load == "force" else mode["y1"](mp.mpf(length))
        for i, (h, cc) in enumerate(zip(hs, cs)):
            c[i, k] = mp.mpf(cc) * mode["y2"](mp.mpf(h))
    return a, b, c


def sigma_min_reference(n, hs, cs, loads):
    a, b, c = state_space(n, hs, cs, loads)
    p, m = len(hs), len(loads)
    blocks = []
    ak = mp.eye(2 * n)
    for _ in range(4 * n - 1):
        blocks.append(c * ak * b)
        ak = a * ak
    mat = mp.zeros(p * (4 * n - 1), m * 2 * n)
    for i in range(4 * n - 1):
        for j in range(min(i + 1, 2 * n)):
            blk = blocks[i - j]
            for r in range(p):
                for q in range(m):
                    mat[i * p + r, j * m + q] = blk[r, q]
    sv = mp.svd_r(mat, compute_uv=False)
    return min(sv[i] for i in range(len(sv)))


def evaluate(n, hs, cs, loads):
    out = subprocess.run(
        [BIN, "design", "--beam", "unit", "--modes", str(n), "--evaluate", "--json",
         "--gauge-position", ",".join(hs), "--strain-per-curvature", ",".join(cs), "--loads", ",".join(loads)],
        check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


CASES = [
    (["0.3", "0.6"], ["1", "1"], ["force"]),
    (["0.2", "0.7"], ["1", "-1"], ["force", "moment"]),
    (["0.15", "0.5", "0.85"], ["1", "1", "1"], ["force"]),
    (["0.15", "0.5", "0.85"], ["1", "0.5", "1"], ["force", "moment"]),
]


@pytest.mark.parametrize("hs, cs, loads", CASES)
@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_block_sigma_min_matches_mpmath(n, hs, cs, loads):
    check_sigma_min(n, hs, cs, loads)


@pytest.mark.parametrize("n", [7, 8])
def test_block_sigma_min_matches_mpmath_at_n_7_and_8(n):
    check_sigma_min(n, ["0.2", "0.7"], ["1", "-1"], ["force", "moment"])
    check_sigma_min(n, ["0.3", "0.6"], ["1", "1"], ["force"])


def check_sigma_min(n, hs, cs, loads):
    got = evaluate(n, hs, cs, loads)
    ref = sigma_min_reference(n, hs, cs, loads)
    rel = abs(got["sigma_min"] - float(ref)) / float(ref)
    assert rel < 1e-6, f"N={n} {hs} {loads}: {got['sigma_min']} vs {mp.nstr(ref, 15)}"


def rosenbrock(a, b, c, z):
    """The Rosenbrock matrix [z I - A, -B; C, 0]."""
    n2, m, p = a.rows, b.cols, c.rows
    r = mp.zeros(n2 + p, n2 + m)
    for i in range(n2):
        for j in range(n2):
            r[i, j] = (z if i == j else 0) - a[i, j]
        for j in range(m):
            r[i, n2 + j] = -b[i, j]
    for i in range(p):
        for j in range(n2):
            r[n2 + i, j] = c[i, j]
    return r


def rosenbrock_deficiency(a, b, c, z):
    sv = mp.svd_c(rosenbrock(a, b, c, z), compute_uv=False)
    vals = [sv[i] for i in range(len(sv))]
    return min(vals) / max(vals)


@pytest.mark.parametrize("n", [3, 4, 5])
def test_every_reported_zero_is_an_invariant_zero_and_none_is_missed(n):
    # Square systems (force and moment from two gauges) have 2N - 4 finite zeros here;
    # each makes the Rosenbrock matrix rank-deficient, a point beside it does not.
    hs, cs, loads = ["0.2", "0.7"], ["1", "-1"], ["force", "moment"]
    got = evaluate(n, hs, cs, loads)
    a, b, c = state_space(n, hs, cs, loads)
    assert got["zeros"], got
    for re, im in got["zeros"]:
        z = mp.mpc(re, im)
        at = rosenbrock_deficiency(a, b, c, z)
        assert at < 1e-9, (n, re, im)
        assert rosenbrock_deficiency(a, b, c, z * mp.mpf("1.01") + mp.mpc(0, 0.05)) > 1e3 * at
    # And the reported count is the determinant's degree: det of the square system
    # matrix is a polynomial in z; sample it on a circle and count its roots inside a
    # radius beyond every reported zero by the argument principle.
    rmax = max(abs(mp.mpc(re, im)) for re, im in got["zeros"]) * 2
    def det(z):
        return mp.det(rosenbrock(a, b, c, z))  # square here: as many gauges as loads
    samples = 400
    winding = mp.mpf(0)
    prev = det(rmax)
    for k in range(1, samples + 1):
        cur = det(rmax * mp.expj(2 * mp.pi * k / samples))
        winding += mp.arg(cur / prev)
        prev = cur
    assert int(mp.nint(winding / (2 * mp.pi))) == len(got["zeros"])


def test_a_tall_system_has_no_finite_zeros_where_its_rows_share_none():
    # Gauges at 0.3 and 0.6 alone each have zeros at N = 6; the pair has none in common.
    got = evaluate(6, ["0.3", "0.6"], ["1", "1"], ["force"])
    assert got["zeros"] == [] and got["max_zero_real"] is None and got["admissible"]
    a, b, c = state_space(6, ["0.3", "0.6"], ["1", "1"], ["force"])
    single = evaluate(6, ["0.3"], ["1"], ["force"])
    assert not single["admissible"]
    # Each zero of gauge 1 alone leaves the pair's Rosenbrock matrix full rank.
    for re, im in single["zeros"]:
        assert rosenbrock_deficiency(a, b, c, mp.mpc(re, im)) > 1e-9
