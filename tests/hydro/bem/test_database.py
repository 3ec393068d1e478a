"""HydroDatabase on the small synthetic database (tests/conftest.py): schema, symmetry, interpolation."""

import dataclasses
import math
import shutil

import numpy as np
import pytest
import xarray as xr

from hydro.bem.database import HydroDatabase
from hydro.bem.dbfile import SCHEMA_VERSION, read_database, write_database
from hydro.constants import Y_MIRROR_SIGNS

S = np.asarray(Y_MIRROR_SIGNS)


# ----------------------------------------------------------------------------------- file and provenance
def test_provenance(tiny_db, tiny_cfg):
    a = tiny_db.ds.attrs
    assert a["schema_version"] == SCHEMA_VERSION
    assert a["config_sha256"] == tiny_cfg.sha256()
    assert a["capytaine_version"].startswith("3.")
    assert a["rho_kg_m3"] == tiny_cfg.water.rho_kg_m3 and a["g_m_s2"] == tiny_cfg.water.g_m_s2
    for key in ("auh_mesh_sha256", "ship_mesh_sha256", "ship_lid_sha256"):
        assert len(a[key]) == 64
    assert a["auh_panels"] == 6 * 12
    assert tiny_db.ds["near_added_mass"].attrs["units"].startswith("kg")
    assert tiny_db.ds["omega"].attrs["units"] == "rad/s"


def test_expected_config_mismatch(tiny_db_path, tiny_cfg):
    other = dataclasses.replace(tiny_cfg, headings_deg=(0.0, 90.0))
    with pytest.raises(ValueError, match="was built from config .* but config .* was expected"):
        HydroDatabase(tiny_db_path, expect_config=other)


def test_a_database_whose_config_kept_yaml_integers_still_reads(tiny_db_path, tiny_cfg, tmp_path):
    """Before the declarative configs a YAML integer in a float field stayed an integer in the stored config and its
    hash; such a file must still read, and match its configuration by value."""
    import json

    from hydro.bem.config import config_sha256

    ds = xr.load_dataset(tiny_db_path, engine="h5netcdf")
    stored = json.loads(ds.attrs["config_json"])
    assert stored["water"]["rho_kg_m3"] == 1025.0
    stored["water"]["rho_kg_m3"] = 1025  # as an earlier version wrote `rho_kg_m3: 1025`
    ds.attrs["config_json"] = json.dumps(stored)
    ds.attrs["config_sha256"] = config_sha256(stored)
    assert ds.attrs["config_sha256"] != tiny_cfg.sha256()
    old = tmp_path / "old.nc"
    ds.to_netcdf(old, engine="h5netcdf")
    db = HydroDatabase(old, expect_config=tiny_cfg)
    assert db.cfg == tiny_cfg and db.cfg.water.rho_kg_m3 == 1025.0
    ds.attrs["config_sha256"] = tiny_cfg.sha256()  # a hash that is not the stored form's: altered
    ds.to_netcdf(tmp_path / "altered.nc", engine="h5netcdf")
    with pytest.raises(ValueError, match="the file was altered"):
        HydroDatabase(tmp_path / "altered.nc")


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="hydro database not found"):
        HydroDatabase(tmp_path / "absent.nc")


def test_corrupted_file(tmp_path, tiny_db_path):
    bad = tmp_path / "bad.nc"
    bad.write_bytes(tiny_db_path.read_bytes()[:5000])
    with pytest.raises(ValueError, match="is not a readable netCDF hydro database"):
        HydroDatabase(bad)


def _rewrite(tmp_path, tiny_db_path, edit):
    ds = xr.load_dataset(tiny_db_path, engine="h5netcdf")
    edit(ds)
    out = tmp_path / "edited.nc"
    write_database(ds, out)
    return out


def test_wrong_schema_version(tmp_path, tiny_db_path):
    def edit(ds):
        ds.attrs["schema_version"] = SCHEMA_VERSION + 99

    with pytest.raises(ValueError, match=f"schema_version = {SCHEMA_VERSION + 99}"):
        read_database(_rewrite(tmp_path, tiny_db_path, edit))


def test_missing_variable(tmp_path, tiny_db_path):
    with pytest.raises(ValueError, match=r"variables missing from the database: \['near_added_mass'\]"):
        read_database(_rewrite(tmp_path, tiny_db_path, lambda ds: ds.__delitem__("near_added_mass")))


def test_non_finite_values(tmp_path, tiny_db_path):
    def edit(ds):
        ds["alone_added_mass"][0, 0, 0, 0] = np.nan

    with pytest.raises(ValueError, match="alone_added_mass holds non-finite values"):
        read_database(_rewrite(tmp_path, tiny_db_path, edit))


def test_tampered_config(tmp_path, tiny_db_path):
    def edit(ds):
        ds.attrs["config_json"] = ds.attrs["config_json"].replace('"mass_kg": 122.6', '"mass_kg": 123.6')

    with pytest.raises(ValueError, match="does not match its own config_json"):
        read_database(_rewrite(tmp_path, tiny_db_path, edit))


def test_atomic_write_keeps_old_file_on_failure(tmp_path, tiny_db_path, monkeypatch):
    target = tmp_path / "db.nc"
    shutil.copy(tiny_db_path, target)
    before = target.read_bytes()
    ds = xr.load_dataset(tiny_db_path, engine="h5netcdf")

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", boom)
    with pytest.raises(OSError, match="disk full"):
        write_database(ds, target)
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["db.nc"]


# ----------------------------------------------------------------------------------------- symmetry
def test_mirror_matches_a_direct_solve_on_the_other_side(tiny_db, tiny_cfg):
    """The y > 0 half comes from the y < 0 solves by symmetry; check it against a solve at y > 0."""
    from hydro.bem import solve as bem
    from hydro.bem.config import NearGridConfig

    ng = NearGridConfig(x_m=(1.5,), y_m=(-1.0,), z_m=(-1.5,), low_stride=0)
    object.__setattr__(ng, "y_m", (1.0,))  # bypass the y ≤ 0 rule for this one check
    direct = bem.run_task(bem.Task("near", (0, 0, 0)), dataclasses.replace(tiny_cfg, near_grid=ng))
    ds = tiny_db.ds.sel(near_x=1.5, near_y=1.0, near_z=-1.5)
    am = ds["near_added_mass"].values
    assert np.allclose(am, direct["added_mass"], rtol=2e-3, atol=2e-3 * np.abs(am).max())
    exc = ds["near_froude_krylov_re"].values + 1j * ds["near_froude_krylov_im"].values
    assert np.allclose(exc, direct["froude_krylov"], rtol=2e-3, atol=2e-3 * np.abs(exc).max())
    dif = ds["near_diffraction_re"].values + 1j * ds["near_diffraction_im"].values
    assert np.allclose(dif, direct["diffraction"], rtol=5e-3, atol=5e-3 * np.abs(dif).max())
    cpl = ds["near_coupling_damping"].values
    assert np.allclose(cpl, direct["coupling_damping"], rtol=5e-3, atol=5e-3 * np.abs(cpl).max())


@pytest.mark.parametrize("pos", [(1.5, -1.0, -1.5), (0.7, -1.6, -2.0), (5.5, -7.3, -1.5)])
@pytest.mark.parametrize("heading_deg", [30.0, 90.0, 160.0])
def test_coefficients_are_mirror_symmetric(tiny_db, pos, heading_deg):
    h = math.radians(heading_deg)
    a = tiny_db.coefficients(pos, 1.3, h)
    b = tiny_db.coefficients((pos[0], -pos[1], pos[2]), 1.3, -h)
    sc = np.outer(S, S)
    assert np.allclose(b.added_mass, sc * a.added_mass, atol=1e-6 * np.abs(a.added_mass).max())
    assert np.allclose(b.excitation, S * a.excitation, atol=1e-5 * np.abs(a.excitation).max())
    assert np.allclose(b.coupling, sc * a.coupling, atol=1e-5 * np.abs(a.coupling).max())


# ------------------------------------------------------------------------------------ interpolation
def _alone_correction(db, pos, w_index, h):
    """(fine alone − alone on the multibody mesh) at ``pos``: what the database adds to a multibody value."""
    from hydro.bem.dbfile import complex_var
    from hydro.bem.farfield import rotate_axisymmetric
    from hydro.conventions import incident_phase

    ds = db.ds
    iz = int(np.argmin(np.abs(ds.near_z.values - pos[2])))
    jw = int(np.argmin(np.abs(ds.near_omega.values - db.omegas[w_index])))  # a frequency the multibody solved
    coarse = (complex_var(ds, "near_alone_froude_krylov") + complex_var(ds, "near_alone_diffraction"))[iz, jw]
    fine = db.alone_coefficients(w_index, pos[2])[2]
    k = db.k[w_index]
    x = (rotate_axisymmetric(fine, h) - rotate_axisymmetric(coarse, h)) * incident_phase(k, h, pos[0], pos[1])
    a = db.alone_coefficients(w_index, pos[2])[0] - ds["near_alone_added_mass"].values[iz, jw]
    return x, a


def test_grid_nodes_reproduce_stored_values(tiny_db):
    """At a node: the stored multibody value, with the AUH's own part from the fine alone mesh."""
    ds = tiny_db.ds
    iw, ih = 2, 2
    w, h = float(ds.omega[iw]), float(ds.heading[ih])
    jw = int(np.argmin(np.abs(ds.near_omega.values - w)))  # the multibody is solved at every 2nd frequency
    assert ds.near_omega.values[jw] == pytest.approx(w)
    node = ds.isel(near_x=1, near_y=1, near_z=0, near_omega=jw, heading=ih)
    pos = (float(node.near_x), float(node.near_y), float(node.near_z))
    c = tiny_db.coefficients(pos, w, h, model="near")
    stored = (node["near_froude_krylov_re"] + node["near_diffraction_re"]).values + 1j * (
        node["near_froude_krylov_im"] + node["near_diffraction_im"]).values
    dx, da = _alone_correction(tiny_db, pos, iw, h)
    assert np.allclose(c.excitation, stored + dx, rtol=1e-5, atol=1e-6 * np.abs(stored).max())
    assert np.allclose(c.added_mass, node["near_added_mass"].values + da, rtol=1e-5, atol=1e-5)
    assert np.abs(dx).max() > 1e-3 * np.abs(stored).max()  # the correction is not empty: the meshes differ


def test_incident_phase_handled_between_nodes(tiny_db, tiny_cfg):
    """Between near-grid nodes the interpolated excitation matches a direct solve there; interpolating
    the stored excitation as it is (incident phase left in) is several times worse."""
    from hydro.bem import solve as bem
    from hydro.bem.config import NearGridConfig

    x_mid = 2.5  # between the nodes x = 1.5 and 3.5
    pos = (x_mid, -1.0, -1.5)
    cfg = dataclasses.replace(tiny_cfg, near_grid=NearGridConfig(x_m=(x_mid,), y_m=(-1.0,), z_m=(-1.5,), low_stride=0))
    direct = bem.run_task(bem.Task("near", (0, 0, 0)), cfg)
    ds = tiny_db.ds
    iw, ih = 3, 0  # ω = 2 rad/s (λ = 15 m against a node spacing of 2 m), following sea
    w, h = float(ds.omega[iw]), float(ds.heading[ih])
    dx, _ = _alone_correction(tiny_db, pos, iw, h)
    truth = direct["froude_krylov"][-1, ih] + direct["diffraction"][-1, ih] + dx  # the multibody's last ω is ω[3]
    ours = tiny_db.coefficients(pos, w, h, model="near").excitation
    sel = ds.isel(near_omega=iw - 1, heading=ih, near_z=0).sel(near_y=-1.0)  # ω index 3 is near_omega's 2
    raw = (sel["near_froude_krylov_re"] + sel["near_diffraction_re"]).values + 1j * (
        sel["near_froude_krylov_im"] + sel["near_diffraction_im"]).values
    naive = np.array([np.interp(x_mid, sel.near_x.values, raw[:, i].real) + 1j *
                      np.interp(x_mid, sel.near_x.values, raw[:, i].imag) for i in range(6)]) + dx
    err_ours = np.linalg.norm(ours - truth) / np.linalg.norm(truth)
    err_naive = np.linalg.norm(naive - truth) / np.linalg.norm(truth)
    print(f"midpoint excitation error: ours {err_ours:.4f}, naive {err_naive:.4f}")
    assert err_ours < 0.03
    assert err_ours < 0.5 * err_naive


def test_far_interpolation_between_field_points(tiny_db, tiny_cfg):
    """The far model between field points against the same model on a grid twice as fine."""
    from hydro.bem.build import build_database
    from hydro.bem.config import FarGridConfig

    cfg = dataclasses.replace(tiny_cfg, far_grid=FarGridConfig(half_width_m=12.0, spacing_m=0.5, z_m=-1.5))
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        path, _ = build_database(cfg, Path(tmp) / "fine.nc", Path(__file__).resolve().parents[3] / ".cache"
                                 / "hydro-tests", progress=False)
        fine = HydroDatabase(path)
        errs = []
        for pos in ((6.5, -4.5, -1.5), (-8.5, -9.5, -1.5), (0.5, -6.5, -1.5)):
            for h in (0.0, math.pi / 2):
                a = tiny_db.coefficients(pos, 2.0, h, model="far")
                b = fine.coefficients(pos, 2.0, h, model="far")
                scat_a = a.excitation - tiny_db.coefficients(pos, 2.0, h, model="alone").excitation
                scat_b = b.excitation - fine.coefficients(pos, 2.0, h, model="alone").excitation
                errs.append(np.linalg.norm(scat_a - scat_b) / np.linalg.norm(scat_b))
                errs.append(np.linalg.norm(a.coupling - b.coupling) / np.linalg.norm(b.coupling))
    print(f"far interpolation, 1 m grid vs 0.5 m grid: max relative difference {max(errs):.4f}")
    assert max(errs) < 0.05, errs


def test_frequency_interpolation_combines_the_stored_frequencies(tiny_db):
    """Between stored frequencies the coefficients are the ω-weights' combination of the stored ones (the weights
    themselves: test_frequency_weights_reproduce_polynomials)."""
    pos, h = (0.0, -5.0, -1.5), 0.3
    wm = 0.5 * float(tiny_db.omegas[1] + tiny_db.omegas[2])
    am = tiny_db.coefficients(pos, wm, h).added_mass
    stored = {i: tiny_db.coefficients(pos, float(tiny_db.omegas[i]), h).added_mass for i in range(len(tiny_db.omegas))}
    assert np.allclose(am, sum(wt * stored[i] for i, wt in tiny_db._omega_weights(wm)), rtol=1e-9, atol=1e-9)


# --------------------------------------------------------------------------- near / far, blending
def test_near_and_far_models_agree_in_the_overlap(tiny_db):
    errs = []
    for pos in ((0.0, -2.0, -1.5), (3.5, -1.5, -1.5), (-3.5, -2.0, -1.5)):
        for w in (1.0, 2.0):
            for h in (0.0, math.pi / 2, 3 * math.pi / 4):
                n = tiny_db.coefficients(pos, w, h, model="near")
                f = tiny_db.coefficients(pos, w, h, model="far")
                errs.append(np.linalg.norm(n.excitation - f.excitation) / np.linalg.norm(n.excitation))
    print(f"near/far excitation in the overlap: max relative difference {max(errs):.4f}")
    assert max(errs) < 0.1, max(errs)


def test_blend_is_continuous(tiny_db):
    b = tiny_db.cfg.blend
    beam = tiny_db.cfg.ship.beam_m
    for d in (b.inner_m, 0.5 * (b.inner_m + b.outer_m), b.outer_m):
        y = -(0.5 * beam + d)
        lo = tiny_db.coefficients((0.0, y + 1e-4, -1.5), 1.5, 1.0)
        hi = tiny_db.coefficients((0.0, y - 1e-4, -1.5), 1.5, 1.0)
        assert np.linalg.norm(lo.excitation - hi.excitation) < 1e-3 * np.linalg.norm(lo.excitation)
        assert np.linalg.norm(lo.coupling - hi.coupling) < 1e-3 * np.linalg.norm(lo.coupling)
    assert tiny_db.blend_weight(0.0, -(0.5 * beam + b.inner_m)) == 1.0
    assert tiny_db.blend_weight(0.0, -(0.5 * beam + b.outer_m)) == 0.0


def test_alone_model_ignores_the_ship(tiny_db):
    c = tiny_db.coefficients((0.0, -1.0, -1.5), 1.5, 0.0, model="alone")
    assert not np.any(c.coupling)
    far = tiny_db.coefficients((0.0, -11.0, -1.5), 1.5, 0.0, model="alone")
    assert np.allclose(np.abs(far.excitation), np.abs(c.excitation))  # only the phase moves


# ------------------------------------------------------------------------------------------ bad input
@pytest.mark.parametrize("pos, match", [
    ((0.0, 0.0, -0.5), r"inside the ship's hull"),
    ((0.0, -5.0, -0.1), r"position z = -0.1 m puts the AUH's top at 0.157 m, above the free surface; allowed z < "),
    ((0.0, -5.0, -0.7), r"position z \(m\) = -0.7 is outside the allowed range \[-4, -1\]"),
    ((0.0, -5.0, -9.0), r"position z \(m\) = -9 is outside the allowed range \[-4, -1\]"),
    ((40.0, 0.0, -1.5), r"position x \(m\) = 40 is outside the allowed range \[-12, 12\]"),
])
def test_bad_positions(tiny_db, pos, match):
    with pytest.raises(ValueError, match=match):
        tiny_db.coefficients(pos, 1.0, 0.0)


@pytest.mark.parametrize("omega", [0.1, 2.5, -1.0])
def test_frequency_outside(tiny_db, omega):
    with pytest.raises(ValueError, match=r"omega \(rad/s\) = .* is outside the allowed range \[0.5, 2\]"):
        tiny_db.coefficients((0.0, -5.0, -1.5), omega, 0.0)


def test_heading_outside_sparse_set(tiny_db):
    db = HydroDatabase.__new__(HydroDatabase)
    db.headings = np.radians([0.0, 90.0, 180.0, 270.0])
    assert db.check_heading(math.radians(90.0)) == pytest.approx(math.pi / 2)
    with pytest.raises(ValueError, match=r"heading = 45.00° lies between stored headings 0.0° and 90.0°"):
        db.check_heading(math.radians(45.0))
    assert tiny_db.check_heading(math.radians(-30.0)) == pytest.approx(math.radians(330.0))


def test_unknown_dof():
    with pytest.raises(ValueError, match=r"dof = 'heav' is not a DOF name; allowed: \['surge'"):
        HydroDatabase.dof_index("heav")


def test_unknown_model(tiny_db):
    with pytest.raises(ValueError, match=r"model = 'mid'; allowed"):
        tiny_db.coefficients((0.0, -5.0, -1.5), 1.0, 0.0, model="mid")


def test_frequency_weights_reproduce_polynomials(tiny_db, default_db):
    """Over ω the coefficients are interpolated by cubic Hermite: exact for quadratics, end intervals included."""
    for db in (tiny_db, default_db):
        w_axis = db.omegas
        for omega in np.linspace(w_axis[0], w_axis[-1], 57):
            wts = db._omega_weights(float(omega))
            idx = np.array([i for i, _ in wts])
            wt = np.array([v for _, v in wts])
            for p in range(3):
                assert np.dot(wt, w_axis[idx] ** p) == pytest.approx(omega**p, rel=1e-9)
        for iw in (0, 3, len(w_axis) - 1):  # at a stored frequency, that frequency alone
            assert db._omega_weights(float(w_axis[iw])) == [(iw, pytest.approx(1.0))]
