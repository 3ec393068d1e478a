"""The ship's self-influence, kept across AUH positions: BEM matrices assembled from blocks.

Every multibody mesh ends with the ship's panels (hull, then lid), the same at every AUH position; the ship–ship
blocks of the influence matrices S and K (592² of 792² panel pairs for the default meshes, 60 % of a matrix build)
depend only on the Green function's inputs (frequency, free surface, depth, formulation). :class:`KeptBlocks` names
that mesh, recognises meshes whose last panels match it in every value the Green function reads, and assembles
their matrices from the blocks with the ship's taken from a cache. Capytaine's Green function evaluates every panel
pair on its own, so the assembled matrices equal the whole-mesh ones bit for bit (tests/hydro/bem/test_bem_engine.py).

Capytaine itself is not imported here: :class:`hydro.bem.solve._CachingEngine` hands its meshes and Green function in.
"""

from __future__ import annotations

from typing import Any

import numpy as np

KEPT_BLOCKS = 40
"""Ship blocks kept (S and K, 5.6 MB a frequency in single precision): more than a build's frequencies."""


class PanelBlock:
    """Panels ``sl`` of a mesh, with the attributes Capytaine's Green function reads from a mesh (no new Mesh)."""

    def __init__(self, mesh: Any, sl: slice) -> None:
        self.vertices = mesh.vertices
        self.faces = mesh.faces[sl]
        self.faces_centers, self.faces_normals = mesh.faces_centers[sl], mesh.faces_normals[sl]
        self.faces_areas, self.faces_radiuses = mesh.faces_areas[sl], mesh.faces_radiuses[sl]
        self.quadrature_points = tuple(q[sl] for q in mesh.quadrature_points)
        self.nb_faces = len(self.faces_centers)


def panel_geometry(mesh: Any, sl: slice) -> tuple[np.ndarray, ...]:
    """Everything Capytaine's Green function reads of panels ``sl`` (vertices per panel, centres, normals, ...)."""
    faces = np.asarray(mesh.faces)[sl]
    return (np.asarray(mesh.vertices)[faces], mesh.faces_centers[sl], mesh.faces_normals[sl], mesh.faces_areas[sl],
            mesh.faces_radiuses[sl], *(q[sl] for q in mesh.quadrature_points))


class KeptBlocks:
    """The kept mesh's self-influence blocks, per Green-function input, and the assembly of matrices from them."""

    def __init__(self) -> None:
        self._kept: tuple[Any, tuple[np.ndarray, ...]] | None = None
        self._blocks: dict[tuple[Any, ...], tuple[np.ndarray, np.ndarray]] = {}
        self._split_of: tuple[Any, int | None] | None = None
        self.hits = 0
        """How many assemblies took the kept block from the cache."""

    def __len__(self) -> int:
        return len(self._blocks)

    def keep(self, mesh: Any) -> None:
        """Keep the self-influence blocks of ``mesh`` (a plain mesh) for meshes that end with its panels."""
        if self._kept is not None and self._kept[0] is mesh:
            return
        self._kept = (mesh, panel_geometry(mesh, slice(None)))
        self._blocks.clear()
        self._split_of = None

    def head_size(self, mesh: Any) -> int | None:
        """Panels before the kept mesh's at the end of ``mesh`` (a plain mesh), or None if it does not end with them."""
        if self._split_of is not None and self._split_of[0] is mesh:
            return self._split_of[1]
        n_head: int | None = None
        if self._kept is not None:
            kept, geometry = self._kept
            n = mesh.nb_faces - kept.nb_faces
            tail = panel_geometry(mesh, slice(n, None)) if n >= 0 else ()
            if n >= 0 and all(np.array_equal(a, b) for a, b in zip(tail, geometry, strict=True)):
                n_head = n
        self._split_of = (mesh, n_head)
        return n_head

    def assemble(self, green_function: Any, mesh: Any, **gf_params: Any) -> tuple[np.ndarray, np.ndarray] | None:
        """S and K of ``mesh`` on itself (diagonal term included) from blocks, or None if it does not end as kept.

        The matrices are in Capytaine's (Fortran) memory order, which the rounding of its products follows.
        """
        n_head = self.head_size(mesh)
        if n_head is None:
            return None
        gf_params.setdefault("early_dot_product", True)
        head, tail = PanelBlock(mesh, slice(0, n_head)), PanelBlock(mesh, slice(n_head, None))
        key = tuple(sorted(gf_params.items()))
        kept = self._blocks.pop(key, None)
        if kept is None:
            kept = green_function.evaluate(tail, tail, diagonal_term_in_double_layer=True, **gf_params)
        else:
            self.hits += 1
        self._blocks[key] = kept  # most recent last
        while len(self._blocks) > KEPT_BLOCKS:
            self._blocks.pop(next(iter(self._blocks)))
        if n_head == 0:
            return kept[0].copy(order="F"), kept[1].copy(order="F")
        hh = green_function.evaluate(head, head, diagonal_term_in_double_layer=True, **gf_params)
        ht = green_function.evaluate(head, tail, diagonal_term_in_double_layer=False, **gf_params)
        th = green_function.evaluate(tail, head, diagonal_term_in_double_layer=False, **gf_params)
        out = []
        for m in range(2):  # S, then K
            a = np.empty((mesh.nb_faces, mesh.nb_faces), dtype=kept[m].dtype, order="F")
            a[:n_head, :n_head], a[:n_head, n_head:] = hh[m], ht[m]
            a[n_head:, :n_head], a[n_head:, n_head:] = th[m], kept[m]
            out.append(a)
        return out[0], out[1]
