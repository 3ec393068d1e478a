"""Gymnasium environments of AUH recovery (built on :mod:`hydro`)."""
