"""The node table's per-node values against the database's public coefficients at the stored frequencies.

:func:`hydro.sim.table.node_coefficients` evaluates each model once per frequency for every heading. The
reference here is :meth:`HydroDatabase.coefficients` itself, asked per heading, with the ship's part of the load
split off as the kernel recombines it: scattered-phase envelope (near model), outgoing-phase envelope (far model),
the coupling relative to e^{−ikd}.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydro.bem.farfield import outgoing_phase
from hydro.conventions import incident_phase
from hydro.sim import table as vt

HEADS = (0.0, math.pi / 2, 0.3, 3.5)  # stored ones and two between them


def _reference(db, p: np.ndarray, h: float, alone: bool):  # type: ignore[no-untyped-def]
    """(A, B, scattered envelope, outgoing envelope, coupling envelope) per stored ω from ``coefficients``."""
    nw = len(db.omegas)
    a, b = np.empty((nw, 6, 6)), np.empty((nw, 6, 6))
    es, eo = np.zeros((nw, 6), dtype=complex), np.zeros((nw, 6), dtype=complex)
    cpl = np.zeros((nw, 6, 6), dtype=complex)
    w_near = 0.0 if alone else db.blend_weight(p[0], p[1])
    for iw, w in enumerate(db.omegas):
        k = float(db.k[iw])
        sp = complex(db.scatter_phase(k, h, p[0], p[1]))
        op = complex(outgoing_phase(k, float(db.ship.horizontal_distance(p[0], p[1]))))
        al = db.coefficients(p, float(w), h, model="alone")
        if alone:
            a[iw], b[iw] = al.added_mass, al.damping
            continue
        c = db.coefficients(p, float(w), h, model="blend")
        a[iw], b[iw], cpl[iw] = c.added_mass, c.damping, c.coupling / op
        if w_near > 0.0:
            es[iw] = w_near * (db.coefficients(p, float(w), h, model="near").excitation - al.excitation) / sp
        if w_near < 1.0:
            eo[iw] = (1.0 - w_near) * (db.coefficients(p, float(w), h, model="far").excitation - al.excitation) / op
        # the whole load: the AUH alone plus both parts
        np.testing.assert_allclose(c.excitation, al.excitation + es[iw] * sp + eo[iw] * op,
                                   rtol=1e-10, atol=1e-9 * np.abs(c.excitation).max())
    return a, b, es, eo, cpl


@pytest.mark.parametrize("p", [(3.0, -2.4, -2.0), (6.0, -6.4, -2.0), (3.0, -15.0, -2.0), (12.2, -0.7, -1.3)],
                         ids=["near", "blend zone", "far", "off the bow, shallower"])
@pytest.mark.parametrize("alone", [False, True], ids=["with the ship", "alone"])
def test_node_values_equal_the_database_coefficients(default_db, p, alone: bool) -> None:
    p = np.asarray(p, dtype=float)
    a, b, es, eo, cpl = vt.node_coefficients(default_db, p, HEADS, alone)
    for ih, h in enumerate(HEADS):
        ra, rb, res, reo, rcpl = _reference(default_db, p, h, alone)
        np.testing.assert_allclose(a, ra, rtol=1e-12, atol=1e-12 * np.abs(ra).max())
        np.testing.assert_allclose(b, rb, rtol=1e-12, atol=1e-12 * np.abs(rb).max())
        for got, want in ((es[ih], res), (eo[ih], reo), (cpl, rcpl)):
            scale = max(np.abs(want).max(), 1e-300)
            np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * scale)
    if alone:
        assert not es.any() and not eo.any() and not cpl.any()


def test_nodes_with_the_same_coefficients_share_one_radiation_fit(default_db) -> None:
    p = np.array([0.0, -40.0, -3.0])  # far out: the AUH alone at that depth
    a, b, *_ = vt.node_coefficients(default_db, p, (0.0,), False)
    first = vt.node_radiation(default_db, a, b, -3.0)
    again = vt.node_radiation(default_db, a.copy(), b.copy(), -3.0)
    assert again[1] is first[1]
    other = vt.node_radiation(default_db, *vt.node_coefficients(default_db, np.array([3.0, -2.4, -2.0]), (0.0,),
                                                               False)[:2], -2.0)
    assert other[1] is not first[1] and not np.allclose(other[0], first[0])


def test_alone_heave_load_is_the_heading_0_one_times_the_incident_phase(default_db) -> None:
    """A guard on the reference: a body of revolution's heave load does not turn with the wave's heading."""
    p = np.array([0.0, -45.0, -2.0])
    w, h = float(default_db.omegas[10]), 0.7
    al = default_db.coefficients(p, w, h, model="alone")
    x0 = default_db.alone_coefficients(10, -2.0)[2]
    ip = complex(incident_phase(float(default_db.k[10]), h, p[0], p[1]))
    assert abs(abs(al.excitation[2]) - abs(x0[2])) < 1e-9 * abs(x0[2])
    assert abs(al.excitation[2] / ip - x0[2]) < 1e-9 * abs(x0[2])
