//! `lpvev._native`: the compiled part of the Python package `lpvev`
//! (`python/lpvev/` wraps it in numpy arrays, pandas frames and
//! python-control systems).  Every function is a call of
//! `lpvev_cli::api`, the command line's own code, so `γ*`, the design
//! files and the runs are the command line's, bit for bit; structured
//! results cross as JSON text and raw `f64` bytes.  A failed call raises
//! `InputError` (the command line's exit code 2: bad input, nothing
//! written) or `RunError` (exit code 1: a failed certificate or run), both
//! `LpvevError`s carrying the command's message and `exit_code`.
//!
//! The long calls (design, simulate, replay, solve) release the GIL.

use std::path::PathBuf;

use lpvev_cli::api::{self, Source};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

create_exception!(
    lpvev._native,
    LpvevError,
    PyException,
    "An lpvev call failed; `exit_code` is the command line's code for it."
);
create_exception!(
    lpvev._native,
    InputError,
    LpvevError,
    "Bad input (exit code 2): the message names the file, the field and the value."
);
create_exception!(
    lpvev._native,
    RunError,
    LpvevError,
    "A design whose certificate fails, or a run that stops (exit code 1)."
);

/// The Python exception of an lpvev error.
fn raise(py: Python<'_>, e: api::Error) -> PyErr {
    let err = if e.exit_code == 2 {
        InputError::new_err(e.message)
    } else {
        RunError::new_err(e.message)
    };
    // The attribute is informative; a failure to set it must not hide
    // the error itself.
    let _ = err.value(py).setattr("exit_code", e.exit_code);
    err
}

/// A JSON value as text (always valid JSON).
fn text(v: &serde_json::Value) -> String {
    v.to_string()
}

/// A certified design (the sealed design file, parsed).
#[pyclass(module = "lpvev._native", frozen)]
struct Design {
    inner: api::Design,
}

#[pymethods]
impl Design {
    /// The design file's text (JSON).
    #[getter]
    fn json(&self) -> &str {
        self.inner.json()
    }

    /// The recipe's name.
    #[getter]
    fn recipe(&self) -> &'static str {
        self.inner.recipe()
    }

    /// `γ*`, the certified bound.
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.gamma()
    }

    /// Whether the certificate holds.
    #[getter]
    fn certified(&self) -> bool {
        self.inner.certified()
    }

    /// The spec or design file the design came from.
    #[getter]
    fn origin(&self) -> PathBuf {
        self.inner.origin().to_path_buf()
    }

    /// The gains per vertex, as rows.
    fn vertex_gains(&self) -> Vec<Vec<Vec<f64>>> {
        self.inner.vertex_gains()
    }

    /// The scheduling, as JSON text.
    fn scheduling(&self) -> String {
        text(&self.inner.scheduling())
    }

    /// The fields of `lpvev design --json`, as JSON text.
    fn summary(&self) -> String {
        text(&self.inner.summary())
    }

    /// Writes the design file under the output rules (a file lpvev did
    /// not write is never replaced).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        self.inner.save(&path).map_err(|e| raise(py, e))
    }

    /// The frozen loop at `vx` [m/s], as JSON text: `a`, `b`, `c`, `d`
    /// (rows), `states`, `inputs`, `outputs`, `what`, `vx`, `gamma`.
    fn frozen_loop(&self, py: Python<'_>, vx: f64) -> PyResult<String> {
        let f = self.inner.frozen_loop(vx).map_err(|e| raise(py, e))?;
        let rows = |m: &faer::Mat<f64>| -> Vec<Vec<f64>> {
            (0..m.nrows())
                .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
                .collect()
        };
        let s = &f.system;
        Ok(text(&serde_json::json!({
            "a": rows(s.a()), "b": rows(s.b()), "c": rows(s.c()), "d": rows(s.d()),
            "states": f.states, "inputs": f.inputs, "outputs": f.outputs,
            "what": f.what, "vx": f.vx, "gamma": f.gamma,
        })))
    }
}

/// A TOML input: a path, or the JSON text of a dict (`name` for messages).
fn source<'a>(path: &'a Option<PathBuf>, json: &'a Option<String>, name: &'a str) -> Source<'a> {
    match (path, json) {
        (Some(p), _) => Source::File(p),
        (None, Some(j)) => Source::Json { name, json: j },
        (None, None) => Source::Json { name, json: "{}" },
    }
}

/// Designs from a spec file (`path`) or the JSON text of a spec dict.
#[pyfunction]
#[pyo3(signature = (path=None, json=None))]
fn design(py: Python<'_>, path: Option<PathBuf>, json: Option<String>) -> PyResult<Design> {
    let result = py.detach(|| api::Design::from_spec(source(&path, &json, "spec (dict)")));
    result
        .map(|inner| Design { inner })
        .map_err(|e| raise(py, e))
}

/// Reads a design file; its digest and certificate must verify.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> PyResult<Design> {
    api::Design::load(&path)
        .map(|inner| Design { inner })
        .map_err(|e| raise(py, e))
}

/// A run: (columns, row-major f64 bytes, rows, metrics JSON, warnings).
type Run<'py> = (Vec<String>, Bound<'py, PyBytes>, usize, String, Vec<String>);

fn run<'py>(py: Python<'py>, t: api::Table) -> Run<'py> {
    let mut bytes = Vec::with_capacity(t.rows.len() * t.columns.len() * 8);
    for row in &t.rows {
        for x in row {
            bytes.extend_from_slice(&x.to_ne_bytes());
        }
    }
    (
        t.columns,
        PyBytes::new(py, &bytes),
        t.rows.len(),
        text(&serde_json::Value::Object(t.metrics)),
        t.warnings,
    )
}

/// Simulates a scenario (file or dict JSON) with a design.
#[pyfunction]
#[pyo3(signature = (design, path=None, json=None))]
fn simulate<'py>(
    py: Python<'py>,
    design: &Design,
    path: Option<PathBuf>,
    json: Option<String>,
) -> PyResult<Run<'py>> {
    let result =
        py.detach(|| api::simulate(source(&path, &json, "scenario (dict)"), &design.inner));
    result.map(|t| run(py, t)).map_err(|e| raise(py, e))
}

/// Replays a CSV log with a design and a column map (file or dict JSON).
#[pyfunction]
#[pyo3(signature = (log, design, path=None, json=None))]
fn replay<'py>(
    py: Python<'py>,
    log: PathBuf,
    design: &Design,
    path: Option<PathBuf>,
    json: Option<String>,
) -> PyResult<Run<'py>> {
    let result = py.detach(|| {
        api::replay(
            &log,
            &design.inner,
            source(&path, &json, "column map (dict)"),
        )
    });
    result.map(|t| run(py, t)).map_err(|e| raise(py, e))
}

/// Solves an SDPA file (`lpvev sdp --json`, with `x`), as JSON text.
#[pyfunction]
fn solve_sdp(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    let result = py.detach(|| api::solve_sdp(&path));
    result.map(|v| text(&v)).map_err(|e| raise(py, e))
}

/// `lpvev norm --json` of (A, B, C, D) given as rows, as JSON text.
#[pyfunction]
fn norm(
    py: Python<'_>,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    d: Vec<Vec<f64>>,
) -> PyResult<String> {
    api::norm(&a, &b, &c, &d)
        .map(|v| text(&v))
        .map_err(|e| raise(py, e))
}

/// The module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("LpvevError", m.py().get_type::<LpvevError>())?;
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("RunError", m.py().get_type::<RunError>())?;
    m.add_class::<Design>()?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(replay, m)?)?;
    m.add_function(wrap_pyfunction!(solve_sdp, m)?)?;
    m.add_function(wrap_pyfunction!(norm, m)?)?;
    Ok(())
}
