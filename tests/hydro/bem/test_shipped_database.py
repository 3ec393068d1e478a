"""The database shipped in data/hydro/ was built by `auh hydro build` from the committed config."""

from pathlib import Path

import numpy as np

from hydro.bem.config import load_hydro_config
from hydro.bem.database import HydroDatabase

ROOT = Path(__file__).resolve().parents[3]


def test_provenance_matches_the_committed_config(default_db):
    cfg = load_hydro_config(ROOT / "configs" / "hydro" / "default.yaml")
    assert default_db.ds.attrs["config_sha256"] == cfg.sha256()
    HydroDatabase(default_db.path, expect_config=cfg)  # raises on mismatch


def test_mesh_provenance_matches_this_code(default_db):
    from hydro.bem import solve as bem

    prov = bem.mesh_provenance(default_db.cfg)
    for key in ("auh_panels", "auh_mesh_sha256", "ship_panels", "ship_mesh_sha256", "ship_lid_sha256"):
        assert default_db.ds.attrs[key] == prov[key], key


def test_size_and_coverage(default_db):
    assert default_db.path.stat().st_size <= 80e6  # issue 14's budget
    fx, fy = default_db.far_axes
    assert fx[0] <= -50 and fx[-1] >= 50 and fy[0] <= -42 and fy[-1] >= 42  # 40 m beyond the hull
    assert default_db.omegas[0] <= 0.2 and default_db.omegas[-1] >= 3.5 and len(default_db.omegas) >= 30
    assert np.allclose(np.degrees(default_db.headings), np.arange(0, 360, 45))


def test_near_and_far_agree_in_the_overlap(default_db):
    """Where both models apply (3–6 m from the hull) the AUH's excitation agrees."""
    errs = []
    for pos in ((0.0, -5.0, -2.0), (0.0, -8.0, -2.0), (10.0, -5.0, -2.0), (14.0, -6.0, -2.0), (-12.0, -3.0, -2.0)):
        for w in (0.6, 1.0, 1.8, 2.6, 3.4):
            for h in np.radians([0.0, 45.0, 90.0, 135.0, 180.0]):
                n = default_db.coefficients(pos, w, h, model="near").excitation
                f = default_db.coefficients(pos, w, h, model="far").excitation
                errs.append(np.linalg.norm(n - f) / np.linalg.norm(n))
    print(f"overlap: median {np.median(errs):.4f}, max {np.max(errs):.4f}")
    # measured: median 0.06 %, largest 0.5 % (before the far model took the ship's flow from the fine grid in the
    # blend zone: median 1.5 %, largest 11 % at (14, −6) m, 2.6 rad/s, 45°)
    assert np.median(errs) < 0.005
    assert np.max(errs) < 0.02


def test_the_auh_alone_radiates_past_its_damping_peak_onto_the_solved_infinite_frequency(default_db):
    """B(ω) of the AUH alone rises to a peak and decays within the stored band, at every stored depth, and A(ω) at
    the top frequency is within 2 % of the solved A∞ (diagonal terms; couplings against √(A_ii A_jj))."""
    db = default_db
    assert db.alone_omegas[-1] >= 8.0
    for z in db.alone_z:
        w, a, b, ainf = db.alone_radiation(float(z))
        for i in range(5):  # yaw of a body of revolution radiates nothing
            bi = b[:, i, i]
            peak = int(np.argmax(bi))
            assert 0 < peak < len(w) - 1, (z, i)
            above = np.nonzero(bi >= 0.02 * bi[peak])[0]
            # below 2 % of its peak from some frequency on, well before the top one (measured: from 8.75 rad/s at
            # z = −0.6 m, where the peak is at 4.75 rad/s; the top is 12 rad/s)
            assert w[above[-1]] < 0.9 * w[-1], (z, i, w[above[-1]])
            assert bi[-1] < 1e-3 * bi[peak], (z, i, bi[-1] / bi[peak])
        d = np.sqrt(np.abs(np.outer(np.diag(ainf), np.diag(ainf))))[:5, :5]
        gap = np.abs(a[-1, :5, :5] - ainf[:5, :5]) / d
        assert gap.max() < 0.02, (z, gap.max())


def test_drift_near_and_far_models_agree_in_the_overlap(default_db):
    """Where both drift models apply (3–6 m from the hull), the held AUH's mean drift load agrees."""
    from hydro.freq.drift import DriftModel

    dm = DriftModel(default_db)
    errs = []
    for pos in ((0.0, -5.0, -2.0), (0.0, -8.0, -2.0), (10.0, -5.0, -2.0), (14.0, -6.0, -2.0), (-12.0, -3.0, -2.0)):
        for w in (0.6, 1.0, 1.8, 2.6, 3.4):
            for h in np.radians([0.0, 45.0, 90.0, 135.0, 180.0]):
                n = dm.qtf(pos, w, h, model="near").ww
                f = dm.qtf(pos, w, h, model="far").ww
                errs.append(np.linalg.norm(n[:3] - f[:3]) / np.linalg.norm(n[:3]))
    print(f"drift overlap: median {np.median(errs):.4f}, 90th percentile {np.percentile(errs, 90):.4f}, "
          f"max {np.max(errs):.4f}")
    assert np.median(errs) < 0.05
