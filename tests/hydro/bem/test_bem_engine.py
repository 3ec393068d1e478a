"""The build's matrix engine: the ship's self-influence kept across AUH positions changes no number.

Every multibody mesh ends with the ship's panels, whose mutual influence depends only on the frequency, so
:mod:`hydro.bem.blocks` assembles S and K from blocks with the ship's taken from a cache. The truth it
must keep is Capytaine's own whole-mesh evaluation: the Green function of every panel pair, evaluated in one call
over the merged mesh. Capytaine evaluates each pair on its own, so the assembled matrices must equal those bit for
bit, and so must whole solves; a mesh whose tail differs from the kept ship in any value must not be matched.
"""

from __future__ import annotations

import capytaine as cpt
import numpy as np
import pytest
from capytaine.bem.engines import DefaultMatrixEngine

from hydro.bem import solve as bem
from hydro.bem.blocks import KEPT_BLOCKS
from hydro.bem.config import ShipConfig, WaterConfig
from hydro.bem.tasks import Piece, Task

KW = dict(free_surface=0.0, water_depth=np.inf)


def _engine() -> bem._CachingEngine:
    return bem._CachingEngine(green_function=cpt.Delhommeau(floating_point_precision="float32"))


def _whole(engine: DefaultMatrixEngine, mesh: object, **kw: object) -> tuple[np.ndarray, np.ndarray]:
    """Capytaine's own evaluation over the whole mesh in one call."""
    s, k = engine.green_function.evaluate(mesh, mesh, **KW, **kw)
    return np.asarray(s), np.asarray(k)


@pytest.mark.parametrize("adjoint", [True, False], ids=["source (K)", "potential (D)"])
def test_assembled_matrices_equal_the_whole_mesh_evaluation_bit_for_bit(tiny_cfg, adjoint: bool) -> None:
    eng = _engine()
    ship_mesh = bem._ship_body_cached(tiny_cfg.ship, tiny_cfg.water).mesh_including_lid
    eng.keep(ship_mesh)
    ng = tiny_cfg.near_grid
    for omega in (0.5, 2.0):
        k = omega**2 / tiny_cfg.water.g_m_s2
        for pos in [(ng.x_m[1], ng.y_m[0], ng.z_m[0]), (ng.x_m[3], ng.y_m[1], ng.z_m[0])]:
            mesh = bem.multibody(tiny_cfg.auh, tiny_cfg.ship, tiny_cfg.water, pos).mesh_including_lid
            s, kk = eng._build_matrices_with_symmetries(mesh, mesh, wavenumber=k, adjoint_double_layer=adjoint, **KW)
            s0, k0 = _whole(eng, mesh, wavenumber=k, adjoint_double_layer=adjoint)
            assert s.shape == s0.shape == (mesh.nb_faces, mesh.nb_faces)
            np.testing.assert_array_equal(s, s0)
            np.testing.assert_array_equal(kk, k0)
            # the memory order too: Capytaine's products (S @ sources, the LU) round along it
            assert (s.flags.f_contiguous, kk.flags.f_contiguous) == (s0.flags.f_contiguous, k0.flags.f_contiguous)
    assert eng.blocks.hits == 2, "the second position at each frequency must reuse the ship's block"


def test_a_mesh_that_does_not_end_with_the_kept_ship_is_not_matched(tiny_cfg) -> None:
    eng = _engine()
    eng.keep(bem._ship_body_cached(tiny_cfg.ship, tiny_cfg.water).mesh_including_lid)
    other_ship = ShipConfig(length_m=4.0, beam_m=1.0, draft_m=0.31, panel_size_m=0.5, lid_panel_size_m=0.5)
    ng = tiny_cfg.near_grid
    pos = (ng.x_m[1], ng.y_m[0], ng.z_m[0])
    for mesh in (bem.multibody(tiny_cfg.auh, other_ship, tiny_cfg.water, pos).mesh_including_lid,
                 bem.alone_body(bem.AUH(tiny_cfg.auh, tiny_cfg.water), -1.5).mesh.merged()):
        assert eng.blocks.head_size(mesh) is None
        s, kk = eng._build_matrices_with_symmetries(mesh, mesh, wavenumber=0.3, adjoint_double_layer=True, **KW)
        s0, k0 = _whole(eng, mesh, wavenumber=0.3, adjoint_double_layer=True)
        np.testing.assert_array_equal(s, s0)
        np.testing.assert_array_equal(kk, k0)
    assert eng.blocks.hits == 0


@pytest.mark.parametrize("kind", ["near", "ship"])
def test_whole_pieces_are_unchanged_by_the_kept_blocks(tiny_cfg, monkeypatch, kind: str) -> None:
    """Whole pieces with and without the kept ship block: the same numbers, bit for bit.

    A multibody piece (radiation, diffraction, drift forms) at a second position, and a ship-alone piece, whose whole
    mesh is the kept one (its matrices come from the cache alone).
    """
    warm = Piece(Task("near", (1, 0, 0)), 3)
    piece = Piece(Task("near", (3, 1, 0)), 3) if kind == "near" else Piece(Task("ship", (3,)), None)
    bem.clear_solvers()
    bem.run_piece(warm, tiny_cfg)
    kept = bem.run_piece(piece, tiny_cfg)
    assert bem.solver_for(bem.solver_method(kind)).engine.blocks.hits >= 1
    bem.clear_solvers()
    monkeypatch.setattr(bem._CachingEngine, "keep", lambda self, mesh: None)
    plain = bem.run_piece(piece, tiny_cfg)
    assert bem.solver_for(bem.solver_method(kind)).engine.blocks.hits == 0
    bem.clear_solvers()
    assert set(kept) == set(plain)
    for key in plain:
        np.testing.assert_array_equal(kept[key], plain[key], err_msg=key)


def test_the_kept_blocks_are_bounded(tiny_cfg) -> None:
    eng = _engine()
    eng.keep(bem._ship_body_cached(tiny_cfg.ship, tiny_cfg.water).mesh_including_lid)
    ng = tiny_cfg.near_grid
    mesh = bem.multibody(tiny_cfg.auh, tiny_cfg.ship, WaterConfig(), (ng.x_m[1], ng.y_m[0], ng.z_m[0])
                          ).mesh_including_lid
    for i in range(KEPT_BLOCKS + 3):
        eng._build_matrices_with_symmetries(mesh, mesh, wavenumber=0.1 + 0.01 * i, adjoint_double_layer=True, **KW)
    assert len(eng.blocks) == KEPT_BLOCKS
