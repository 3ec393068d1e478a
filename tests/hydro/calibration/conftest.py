"""Fixtures: the shipped case models (their BEM coefficients ship in data/measured/, so no Capytaine run)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tests.conftest import ROOT

SYNTH = ROOT / "configs" / "calibration" / "flume_synthetic.yaml"
TABLE4 = ROOT / "configs" / "calibration" / "flume_table4.yaml"
NOISE_LOW = {"deg/m": 0.5, "m/m": 0.005}


@pytest.fixture(scope="session")
def synth_model():
    from hydro.calibration.case import load_case
    from hydro.calibration.model import CaseModel

    return CaseModel(load_case(SYNTH), progress=False)


@pytest.fixture(scope="session")
def table4_model():
    from hydro.calibration.case import load_case
    from hydro.calibration.model import CaseModel

    return CaseModel(load_case(TABLE4), progress=False)


@pytest.fixture(scope="session")
def table4_single_height(table4_model):
    """Table 4's design: roll only, one wave height (0.2 m)."""
    from hydro.calibration.model import CaseModel, load_coefficients

    case = dataclasses.replace(table4_model.case, wave_heights_m=(0.2,))
    return CaseModel(case, coefficients=load_coefficients(case, progress=False))


def amplitudes_only(obs):
    """Drop the phases (Table 4 has none)."""
    return dataclasses.replace(obs, value=np.abs(obs.value).astype(complex), has_phase=np.zeros(obs.n, bool))
