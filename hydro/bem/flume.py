"""Small experiments' BEM: the AUH alone (no ship), in open water or between a wave flume's side walls.

The calibration cases (:mod:`hydro.calibration`) take their coefficients from here. Built from :mod:`hydro.bem.solve`'s
solver pieces (Capytaine is imported there only; its solver classes come through it). The walls are images of the
AUH's sources (:mod:`hydro.bem.channel`, :class:`ChannelEngine`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hydro.bem import channel
from hydro.bem.bodies import AUH
from hydro.bem.config import AUHConfig, WaterConfig
from hydro.bem.solve import (
    AUH_NAME,
    GREEN_FUNCTION_PRECISION,
    DefaultMatrixEngine,
    alone_body,
    cpt,
    plain_auh_mesh,
    problems,
    rigid_body,
    solve,
    solver_method,
    split_results,
)


def _sweep(solver: Any, body: Any, water: WaterConfig, omegas: np.ndarray, headings_rad: np.ndarray,
           n_threads: int, label: str, progress: bool) -> dict[str, np.ndarray]:
    """Radiation and diffraction of ``body`` at every frequency, stacked (:func:`solve_auh_alone`'s arrays)."""
    from tqdm.auto import tqdm

    headings = np.asarray(headings_rad, dtype=float)
    out: dict[str, list[np.ndarray]] = {}
    for w in tqdm(np.asarray(omegas, dtype=float), desc=label, disable=not progress):
        pbs = problems(body, float(w), headings, water)
        d = split_results(solve(solver, pbs, n_threads), None, None, len(headings), float(w), pbs)
        for key, v in d.items():
            out.setdefault(key, []).append(v)
    return {key: np.stack(v) for key, v in out.items()}


def solve_auh_alone(auh_cfg: AUHConfig, water: WaterConfig, z_cg: float, omegas: np.ndarray,
                    headings_rad: np.ndarray, n_threads: int = 1, progress: bool = False) -> dict[str, np.ndarray]:
    """The AUH alone (no ship), CG at (0, 0, ``z_cg``), on its axisymmetric mesh: a small experiment's BEM.

    Used for cases such as the reference study's wave flume (finite depth, no host ship).

    Returns
    -------
    dict
        ``added_mass``, ``damping`` (n_omega, 6, 6) about the CG, ``froude_krylov``, ``diffraction``
        (n_omega, n_heading, 6) per m of wave amplitude, phase at the CG, our e^{+iωt} convention.
    """
    body = alone_body(AUH(auh_cfg, water), z_cg)
    solver = cpt.BEMSolver(method=solver_method("alone"))
    return _sweep(solver, body, water, omegas, headings_rad, n_threads, "BEM (AUH alone)", progress)


def _image_mesh(mesh: Any, n: int, width_m: float) -> Any:
    """The n-th image of ``mesh`` between the walls x = ±width/2: mirrored for odd n, at x = nW."""
    return (mesh.mirrored("yOz") if n % 2 else mesh).translated_x(n * width_m)


class ChannelEngine(DefaultMatrixEngine):
    """Capytaine's default engine with a flume's side walls x = ±W/2 as images of the sources (:mod:`.channel`).

    The nearest images (mirrored and translated meshes) go through Capytaine's own Green function, the next as point
    sources of its propagating mode, the rest in that mode's far form. Only the source (indirect) formulation,
    whose matrices are the influence of sources: the images add to them. The matrices of the last mesh pair and
    parameters are kept (a frequency's seven problems share them; Capytaine still factorises them for each).
    """

    def __init__(self, width_m: float, body_size_m: float, n_exact: int = 2, n_point: int = 8, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.width_m, self.body_size_m, self.n_exact, self.n_point = width_m, body_size_m, n_exact, n_point
        self._last: tuple[Any, Any, dict[str, Any], Any] | None = None

    def build_matrices(self, mesh1: Any, mesh2: Any, **gf: Any) -> Any:
        """Capytaine's S and K of ``mesh2``'s sources on ``mesh1``, plus those of every image (numpy arrays)."""
        hit = self._last
        if hit is not None and hit[0] is mesh1 and hit[1] is mesh2 and hit[2] == gf:
            return hit[3]
        if not gf.get("adjoint_double_layer", True):
            raise ValueError("the channel's images are summed for the source (indirect) formulation only")
        depth, k0 = float(gf["water_depth"]), float(gf["wavenumber"])
        if not math.isfinite(depth):
            raise ValueError(f"water.depth_m = {depth}: a flume's walls need a finite water depth; allowed: > 0 m, "
                             "finite")
        channel.check_off_mode(k0, self.width_m)
        s, k = super().build_matrices(mesh1, mesh2, **gf)
        s, k = np.array(s, dtype=complex), np.array(k, dtype=complex)
        exact, point, n_tail = channel.image_tiers(self.width_m, depth, self.body_size_m, self.n_exact, self.n_point)
        opts = {n: v for n, v in gf.items() if n in ("free_surface", "water_depth", "wavenumber")}
        for n in exact:
            si, ki = self.green_function.evaluate(mesh1, _image_mesh(mesh2, n, self.width_m), adjoint_double_layer=True,
                                                  early_dot_product=True, diagonal_term_in_double_layer=False, **opts)
            s += si
            k += ki
        c0 = channel.mode_coefficient(k0, depth)
        geo = (mesh1.faces_centers, mesh1.faces_normals, mesh2.faces_centers, mesh2.faces_areas)
        for part in (channel.point_images(*geo, point, k0, depth, self.width_m, c0),
                     channel.tail_images(*geo, n_tail, k0, depth, self.width_m, c0)):
            s += part[0]
            k += part[1]
        self._last = (mesh1, mesh2, dict(gf), (s, k))
        return s, k


def image_influence(auh_cfg: AUHConfig, water: WaterConfig, z_cg: float, n: int, width_m: float, wavenumber: float
                    ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, ...]]:
    """Capytaine's S and K of the AUH's n-th channel image on the AUH, and the mesh's (centres, normals, areas).

    The independent reference of :mod:`hydro.bem.channel`'s far forms (tests/hydro/bem/test_channel.py).
    """
    mesh = plain_auh_mesh(AUH(auh_cfg, water), z_cg)
    s, k = cpt.Delhommeau().evaluate(mesh, _image_mesh(mesh, n, width_m), free_surface=0.0,
                                     water_depth=water.depth_m, wavenumber=wavenumber, adjoint_double_layer=True,
                                     early_dot_product=True, diagonal_term_in_double_layer=False)
    return np.asarray(s), np.asarray(k), (mesh.faces_centers, mesh.faces_normals, mesh.faces_areas)


def solve_auh_in_channel(auh_cfg: AUHConfig, water: WaterConfig, z_cg: float, omegas: np.ndarray,
                         headings_rad: np.ndarray, width_m: float | None, n_exact: int = 2, n_point: int = 8,
                         n_threads: int = 1, progress: bool = False) -> dict[str, np.ndarray]:
    """The AUH alone between a flume's side walls x = ±``width_m``/2 (None: no walls), CG at (0, 0, ``z_cg``).

    As :func:`solve_auh_alone`, in the source formulation on the plain mesh (the walls break the axisymmetry); with
    ``width_m`` None the same formulation and mesh in open water, so that the walls' increment is taken between
    like solves. ``n_exact``, ``n_point``: :func:`hydro.bem.channel.image_tiers`.
    """
    auh = AUH(auh_cfg, water)
    body = rigid_body(plain_auh_mesh(auh, z_cg), np.array([0.0, 0.0, z_cg]), auh.mass, AUH_NAME)
    gf = cpt.Delhommeau(floating_point_precision=GREEN_FUNCTION_PRECISION["indirect"])
    engine = (DefaultMatrixEngine(green_function=gf) if width_m is None else
              ChannelEngine(float(width_m), auh_cfg.diameter_m, n_exact, n_point, green_function=gf))
    label = "BEM (AUH in the flume)" if width_m is not None else "BEM (AUH alone, source formulation)"
    return _sweep(cpt.BEMSolver(method="indirect", engine=engine), body, water, omegas, headings_rad, n_threads,
                  label, progress)
