"""Semidefinite programs in SDPA sparse format (``.dat-s``), solved by
lpvev's pure-Rust interior-point solver: the same solve as
``lpvev sdp FILE --json``."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Union

import numpy as np

from . import _native

__all__ = ["solve"]


def solve(path: Union[str, "os.PathLike[str]"]) -> Dict[str, Any]:
    """Solves the SDPA file at ``path``.

    Returns the fields of ``lpvev sdp --json`` -- ``status`` (``"optimal"``,
    ``"primal_infeasible"``, ...), ``objective`` (the primal cᵀx, SDPA sign
    convention), ``dual_objective``, ``iterations``, ``solve_seconds``,
    ``primal_residual``, ``dual_residual``, ``relative_gap``,
    ``reduced_accuracy`` -- and ``x``, the primal solution as a numpy array.

    Raises :class:`lpvev.InputError` for a missing or malformed file (the
    message names the file and the line).
    """
    report = json.loads(_native.solve_sdp(os.fspath(path)))
    report["x"] = np.array([np.nan if v is None else v for v in report["x"]], dtype=float)
    return report
