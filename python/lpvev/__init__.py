"""lpvev: certified gain-scheduled (polytopic LPV) observers, fault
detectors and controllers for electric vehicles.

The same designs, files and numbers as the ``lpvev`` command line (the
calls run its code): ``design`` is ``lpvev design``, ``load`` reads a
design file as ``simulate`` and ``replay`` do, ``simulate`` and ``replay``
are those commands without their output folders, ``sdp.solve`` is
``lpvev sdp`` and ``norm`` is ``lpvev norm``.

>>> import lpvev
>>> d = lpvev.design("examples/ch1_observer.toml")      # doctest: +SKIP
>>> d.gamma, d.certified                                 # doctest: +SKIP
>>> run = lpvev.simulate("examples/scenario_sine.toml", d)   # doctest: +SKIP
>>> run.metrics["beta_error_rms_rad"]                    # doctest: +SKIP
>>> sys = d.to_control(20.0)   # python-control StateSpace, ‖sys‖∞ ≤ γ*  # doctest: +SKIP
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterator, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _native, sdp
from ._native import InputError, LpvevError, RunError

__all__ = [
    "Design",
    "Run",
    "design",
    "load",
    "simulate",
    "replay",
    "norm",
    "sdp",
    "LpvevError",
    "InputError",
    "RunError",
]

__version__: str = _native.__version__

PathLike = Union[str, "os.PathLike[str]"]
"""A file path."""

Spec = Union[PathLike, Mapping[str, Any]]
"""A TOML file, or a dict with the file's tables."""


def _source(x: Spec) -> Dict[str, Any]:
    """The keyword arguments of a native call for a path or a dict."""
    if isinstance(x, Mapping):
        return {"json": json.dumps(x, allow_nan=False)}
    return {"path": os.fspath(x)}


class Design:
    """A certified design: the design file ``lpvev design`` writes.

    A design is a value: its certificate held when it was made or loaded
    (a failed one raises instead), and :meth:`save` writes the same bytes
    as ``lpvev design -o`` for the same spec.
    """

    __slots__ = ("_native",)

    def __init__(self, native: "_native.Design") -> None:
        self._native = native

    @property
    def recipe(self) -> str:
        """The recipe's name (``observer``, ``sliding_mode_observer``, ...)."""
        return self._native.recipe

    @property
    def gamma(self) -> float:
        """``γ*``, the certified bound."""
        return self._native.gamma

    @property
    def certified(self) -> bool:
        """Whether the certificate holds (always true for a Design)."""
        return self._native.certified

    @property
    def vertex_gains(self) -> List[np.ndarray]:
        """The gains per vertex of the scheduling polytope."""
        return [np.array(g, dtype=float) for g in self._native.vertex_gains()]

    @property
    def scheduling(self) -> Dict[str, Any]:
        """The scheduling: ``map`` (text), ``v_min_mps``, ``v_max_mps``, ..."""
        return json.loads(self._native.scheduling())

    @property
    def summary(self) -> Dict[str, Any]:
        """The fields ``lpvev design --json`` prints (``gamma``,
        ``certified``, ``lmi_margin``, ``gamma_over_true_peak``, ...)."""
        return json.loads(self._native.summary())

    @property
    def json(self) -> str:
        """The design file's text."""
        return self._native.json

    def to_dict(self) -> Dict[str, Any]:
        """The design file as a dict."""
        return json.loads(self._native.json)

    def save(self, path: PathLike) -> None:
        """Writes the design file to ``path``.

        Under the command line's output rules: a file lpvev did not write is
        never replaced (:class:`InputError`, the file untouched).
        """
        self._native.save(os.fspath(path))

    def frozen(self, vx: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C, D)`` of the frozen loop at the speed ``vx`` [m/s]:
        the system whose H∞ norm ``γ*`` bounds (its peak over the design's
        band for ``finite_frequency_observer`` and ``fault_detector``): the
        observer error system, the closed loop or the residual generator's
        disturbance channel, at the worst at ``vx`` of the uncertainty
        values the design's tightness sweep covers; for
        ``delayed_feedback`` the delay-free loop, at its design speed only."""
        f = json.loads(self._native.frozen_loop(float(vx)))
        return tuple(np.array(f[k], dtype=float).reshape(_shape(f, k)) for k in "abcd")  # type: ignore[return-value]

    def frozen_loop(self, vx: float) -> Dict[str, Any]:
        """The frozen loop of :meth:`frozen` with what describes it:
        ``a``, ``b``, ``c``, ``d`` (numpy arrays), ``states``, ``inputs``,
        ``outputs`` (names), ``what`` (which loop, at which uncertainty
        value), ``vx`` and ``gamma`` (the bound)."""
        f = json.loads(self._native.frozen_loop(float(vx)))
        for k in "abcd":
            f[k] = np.array(f[k], dtype=float).reshape(_shape(f, k))
        return f

    def to_control(self, vx: float) -> Any:
        """The frozen loop at ``vx`` [m/s] as a python-control
        ``StateSpace``, with named states, inputs and outputs; its H∞ norm
        (band peak for ``finite_frequency_observer`` and
        ``fault_detector``) is at most :attr:`gamma` (see :meth:`frozen`).
        Needs the ``control`` package."""
        try:
            import control  # type: ignore[import-not-found]
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError(
                "Design.to_control needs python-control: pip install control"
            ) from e
        f = json.loads(self._native.frozen_loop(float(vx)))
        a, b, c, d = (np.array(f[k], dtype=float).reshape(_shape(f, k)) for k in "abcd")
        return control.ss(
            a,
            b,
            c,
            d,
            states=f["states"],
            inputs=f["inputs"],
            outputs=f["outputs"],
            # python-control names may not hold a '.'.
            name=f"{self.recipe}_vx_{f['vx']:g}".replace(".", "p"),
        )

    def __repr__(self) -> str:
        return f"<lpvev.Design {self.recipe} γ*={self.gamma:.6g} certified={self.certified}>"


def _shape(f: Dict[str, Any], key: str) -> Tuple[int, int]:
    """The shape of matrix ``key`` of a frozen loop (empty ones included)."""
    n, m, p = len(f["states"]), len(f["inputs"]), len(f["outputs"])
    return {"a": (n, n), "b": (n, m), "c": (p, n), "d": (p, m)}[key]


class Run:
    """A run of a design: its table and its metrics.

    ``table`` is a pandas ``DataFrame`` when pandas is installed (and
    ``as_frame`` was not ``False``), else a dict of numpy arrays keyed by
    the column names (units in the names, as in ``trace.csv``).
    ``run.data`` is the table as one 2-D array; ``run["t_s"]`` one column.
    A run unpacks as ``table, metrics = run``.
    """

    __slots__ = ("columns", "data", "metrics", "warnings", "table")

    def __init__(self, native: Tuple[List[str], bytes, int, str, List[str]], as_frame: Optional[bool]) -> None:
        columns, raw, rows, metrics, warnings = native
        self.columns: List[str] = list(columns)
        self.data: np.ndarray = np.frombuffer(raw, dtype=np.float64).reshape(rows, len(columns)).copy()
        self.metrics: Dict[str, Any] = json.loads(metrics)
        self.warnings: List[str] = list(warnings)
        self.table: Any = self._table(as_frame)

    def _table(self, as_frame: Optional[bool]) -> Any:
        if as_frame is not False:
            try:
                import pandas as pd  # type: ignore[import-not-found]
            except ImportError:
                if as_frame:
                    raise
            else:
                return pd.DataFrame(self.data, columns=self.columns)
        return {c: self.data[:, k] for k, c in enumerate(self.columns)}

    def __getitem__(self, column: str) -> np.ndarray:
        try:
            return self.data[:, self.columns.index(column)]
        except ValueError:
            raise KeyError(f"no column {column!r}; the columns are {self.columns}") from None

    def __iter__(self) -> Iterator[Any]:
        return iter((self.table, self.metrics))

    def __repr__(self) -> str:
        return f"<lpvev.Run {self.data.shape[0]} rows × {len(self.columns)} columns>"


def design(spec: Spec) -> Design:
    """Designs and certifies from a spec: a TOML file path or a dict of
    the same tables (``lpvev design SPEC``; the same ``γ*`` and design
    file).

    Raises :class:`InputError` for a bad spec (the message names the file
    or ``spec (dict)``, the field and the value) and :class:`RunError`
    when the certificate fails.
    """
    return Design(_native.design(**_source(spec)))


def load(path: PathLike) -> Design:
    """Reads a design file; its digest and certificate must verify
    (:class:`InputError` otherwise)."""
    return Design(_native.load(os.fspath(path)))


def _design(d: Union[Design, PathLike]) -> "_native.Design":
    return d._native if isinstance(d, Design) else _native.load(os.fspath(d))


def simulate(scenario: Spec, design: Union[Design, PathLike], *, as_frame: Optional[bool] = None) -> Run:
    """Runs ``design`` in closed loop with lpvev's vehicle simulator on
    ``scenario`` (a TOML file or a dict): ``lpvev simulate`` without its
    output folder.  Returns a :class:`Run` (the trace and
    ``metrics.json``'s metrics)."""
    return Run(_native.simulate(_design(design), **_source(scenario)), as_frame)


def replay(
    log: PathLike, design: Union[Design, PathLike], map: Spec, *, as_frame: Optional[bool] = None
) -> Run:
    """Runs ``design``'s online block on a recorded CSV ``log`` with the
    column ``map`` (a TOML file or a dict): ``lpvev replay`` without its
    output folder.  Returns a :class:`Run`."""
    return Run(_native.replay(os.fspath(log), _design(design), **_source(map)), as_frame)


def norm(a: Any, b: Any, c: Any, d: Any) -> Dict[str, Any]:
    """Poles and norms of the continuous-time system ``(A, B, C, D)``
    (``lpvev norm --json``): ``hinf``, ``hinf_frequency`` [rad/s], ``h2``
    (``None`` when unbounded), ``stable``, ``poles`` (complex numpy
    array)."""

    def rows(m: Any) -> List[List[float]]:
        x = np.atleast_2d(np.asarray(m, dtype=float))
        return x.tolist()

    r = json.loads(_native.norm(rows(a), rows(b), rows(c), rows(d)))
    r["poles"] = np.array([complex(re, im) for re, im in r["poles"]], dtype=complex)
    return r
