"""The march (resect.core.raycast) against brute force, where its shortcuts could go wrong.

The march skips every block of the max mipmap the ray passes above, starts again from where a
falling ray comes down to a block's highest post, and descends two levels at a time.  Needles
(single tall posts on a plain) and a plateau make those shortcuts matter: a ray that clears a
needle's tip by a centimetre, one that clips it, one that skims the plateau.  The reference here
knows nothing of the mipmap: the ray's height above the bilinear surface, sampled every
hundredth of a cell along the whole segment.
"""

import numpy as np
import pytest
from resect.core import raycast
from resect.core.dem import DEM

N = 257  # posts a side: eight levels of mipmap


@pytest.fixture(scope="module")
def needles():
    rng = np.random.default_rng(11)
    Z = np.zeros((N, N), dtype=np.float32)
    Z[rng.integers(1, N - 1, 60), rng.integers(1, N - 1, 60)] = rng.uniform(5, 120, 60).astype(np.float32)
    Z[150:190, 40:90] = 30.0  # a plateau with a sheer edge
    Z[60:64, 200:204] = 80.0  # a tower
    return DEM.from_array(Z, (0.0, 1.0, 0.0, 0.0, 0.0, -1.0))


def _clearance(Z, kn, s):
    """The ray's height above the bilinear surface at parameters s (n, m) of its one segment
    (+inf off the DEM: there is no surface there)."""
    p = kn[:, None, 0] + s[..., None] * (kn[:, None, 1] - kn[:, None, 0])  # (n, m, 3)
    off = (p[..., 0] < 0) | (p[..., 0] > N - 1) | (p[..., 1] < 0) | (p[..., 1] > N - 1)
    u = np.clip(p[..., 0], 0, N - 1 - 1e-9)
    v = np.clip(p[..., 1], 0, N - 1 - 1e-9)
    j, i = np.floor(u).astype(int), np.floor(v).astype(int)
    fx, fy = u - j, v - i
    Zd = Z.astype(float)
    h = (Zd[i, j] * (1 - fx) * (1 - fy) + Zd[i, j + 1] * fx * (1 - fy) + Zd[i + 1, j] * (1 - fx) * fy
         + Zd[i + 1, j + 1] * fx * fy)
    return np.where(off, np.inf, p[..., 2] - h)


def _rays(Z, rng, n):
    """Falling rays aimed at the needles' tips, the tower's and the plateau's edges, each a few
    centimetres above or below them, from far and near, steep and grazing."""
    tips = np.argwhere(Z > 0)
    aim = tips[rng.integers(0, len(tips), n)]
    target = np.column_stack([aim[:, 1] + rng.uniform(0, 1, n), aim[:, 0] + rng.uniform(0, 1, n),
                              Z[aim[:, 0], aim[:, 1]] + rng.uniform(-0.05, 0.05, n)])
    ang = rng.uniform(0, 2 * np.pi, n)
    run = np.exp(rng.uniform(np.log(3), np.log(400), n))  # the horizontal run to the aim
    slope = np.where(rng.random(n) < 0.5, rng.uniform(0.005, 0.05, n), rng.uniform(0.05, 3.0, n))
    start = target - np.column_stack([run * np.cos(ang), run * np.sin(ang), -run * slope])
    f = rng.uniform(0.02, 0.5, n)  # on past the aim, below it: the aim at 1 / (1 + f)
    return np.stack([start, target + f[:, None] * (target - start)], axis=1), 1 / (1 + f)


def _samples(kn, aim):
    """Parameters along each ray: every 1/4000 of it, and every 1/4000 of the three cells
    around its aim, where a contact can be a few centimetres deep and wide."""
    run = np.hypot(*(kn[:, 1, :2] - kn[:, 0, :2]).T)
    half = 1.5 / run
    dense = aim[:, None] + np.linspace(-1.0, 1.0, 4001)[None, :] * half[:, None]
    return np.sort(np.concatenate([np.linspace(0.0, 1.0, 4001)[None, :].repeat(len(kn), 0),
                                   np.clip(dense, 0.0, 1.0)], axis=1), axis=1)


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_the_march_finds_the_first_contact_brute_force_finds(needles, engine):
    if engine == "numba":
        pytest.importorskip("numba")
    Z = needles.heights
    kn, aim = _rays(Z, np.random.default_rng(3), 3000)
    seg, s, code = raycast.march(needles, kn, engine=engine)
    hit = code == raycast.HIT
    assert hit.sum() > 1000 and (~hit).sum() > 150  # both outcomes, many of each
    assert set(np.unique(code)) <= {raycast.HIT, raycast.MISS, raycast.BELOW}
    below = code == raycast.BELOW  # a few start inside the tower or over the plateau, under its top
    assert below.sum() < 100 and _clearance(Z, kn[below], np.zeros((below.sum(), 1))).max() <= 1e-6
    kn, aim, s, hit = kn[~below], aim[~below], s[~below], hit[~below]
    # a hit lies on the surface
    assert np.abs(_clearance(Z, kn[hit], s[hit][:, None])).max() < 1e-6
    grazes = 0
    for i in range(0, len(kn), 250):  # 250 rays at a time: 8002 samples each
        r = slice(i, i + 250)
        ss = _samples(kn[r], aim[r])
        clear = _clearance(Z, kn[r], ss)
        # nothing before a hit is below the surface; a miss is above it all along
        until = np.where(hit[r], s[r], np.inf)
        assert np.where(ss < until[:, None] - 1e-9, clear, np.inf).min() > -1e-6
        grazes += int(np.sum(np.nanmin(np.where(ss < until[:, None], clear, np.inf), axis=1) < 0.05))
    assert grazes > 300  # many rays pass within 5 cm of the surface before their hit, or miss by that
