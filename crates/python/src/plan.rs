//! `urkin.plan`: a path file (or the same content as a dict) into a timed trajectory.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict};
use urkin_kinematics::RobotModel;
use urkin_planner::{PlanSettings, Strategy};

use crate::arrays::output;
use crate::robot::Robot;

/// A preset by name, else a model file relative to `base`, with the CLI's message when neither.
fn resolve_robot(name: &str, base: &Path) -> Result<RobotModel, String> {
    if urkin_kinematics::preset_names().any(|p| p == name) {
        return RobotModel::preset(name).map_err(|e| e.to_string());
    }
    let path = base.join(name);
    if path.exists() {
        urkin_formats::load_model(&path).map_err(|e| e.to_string())
    } else {
        Err(format!(
            "robot {name:?} is neither a preset ({}) nor an existing model file",
            urkin_kinematics::preset_names()
                .collect::<Vec<_>>()
                .join(", ")
        ))
    }
}

/// A path file's text from a dict: through JSON (exact for floats) to TOML, every number a
/// float (a path file holds no integers, and `0` for a joint angle is meant as `0.0`).
fn dict_text(dict: &Bound<'_, PyDict>) -> PyResult<String> {
    let json = dict
        .py()
        .import("json")?
        .call_method(
            "dumps",
            (dict,),
            Some(&[("allow_nan", false)].into_py_dict(dict.py())?),
        )
        .map_err(|e| PyValueError::new_err(format!("path dict: {e}")))?;
    let value: serde_json::Value = serde_json::from_str(&json.extract::<String>()?)
        .map_err(|e| PyValueError::new_err(format!("path dict: {e}")))?;
    let table = match to_toml(&value)? {
        toml::Value::Table(table) => table,
        other => {
            return Err(PyValueError::new_err(format!(
                "path dict: {} is not a table",
                other.type_str()
            )));
        }
    };
    toml::to_string(&table).map_err(|e| PyValueError::new_err(format!("path dict: {e}")))
}

fn to_toml(value: &serde_json::Value) -> PyResult<toml::Value> {
    use serde_json::Value as J;
    Ok(match value {
        J::Null => {
            return Err(PyValueError::new_err(
                "path dict: None has no meaning in a path file; leave the key out",
            ));
        }
        J::Bool(b) => toml::Value::Boolean(*b),
        J::Number(n) => toml::Value::Float(n.as_f64().unwrap_or(f64::NAN)),
        J::String(s) => toml::Value::String(s.clone()),
        J::Array(items) => toml::Value::Array(items.iter().map(to_toml).collect::<PyResult<_>>()?),
        J::Object(map) => toml::Value::Table(
            map.iter()
                .map(|(k, v)| Ok((k.clone(), to_toml(v)?)))
                .collect::<PyResult<_>>()?,
        ),
    })
}

/// Plans a path: a path file (`str` or `os.PathLike`; model files named in it are relative to
/// it) or a dict with a path file's keys (model files relative to the working directory), as
/// `urkin plan` does. `strategy` (`"alg1"`, `"alg2"`, `"optimal"`) and `rate` (Hz) override the
/// file's; `allow_jumps` keeps jumps instead of refusing the plan. Runs without the GIL.
///
/// Returns a `Plan`: `t` (N,) s, `q`, `qd`, `qdd` (N, 6) in rad, rad/s, rad/s^2, `tcp`
/// (N, 4, 4) m, `slot` (N,) int8, and `report`, the plan report as `urkin plan --json`
/// prints it. A path the planner refuses raises `ValueError` with the CLI's message.
#[pyfunction]
#[pyo3(signature = (path, strategy = None, rate = None, allow_jumps = false))]
pub fn plan(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    strategy: Option<&str>,
    rate: Option<f64>,
    allow_jumps: bool,
) -> PyResult<Plan> {
    let (text, base, label) = match path.cast::<PyDict>() {
        Ok(dict) => (dict_text(dict)?, PathBuf::new(), "path dict".to_owned()),
        Err(_) => {
            let file: PathBuf = path.extract()?;
            let text = std::fs::read_to_string(&file).map_err(|e| {
                let message = format!("cannot read path file {}: {e}", file.display());
                if e.kind() == std::io::ErrorKind::NotFound {
                    PyFileNotFoundError::new_err(message)
                } else {
                    PyValueError::new_err(message)
                }
            })?;
            let base = file.parent().unwrap_or(Path::new("")).to_owned();
            (text, base, file.display().to_string())
        }
    };
    let refuse = |e: &dyn std::fmt::Display| PyValueError::new_err(format!("{label}: {e}"));
    let (definition, file_settings) =
        urkin_formats::parse_path_file(&text, |name| resolve_robot(name, &base))
            .map_err(|e| refuse(&e))?;
    let mut settings = PlanSettings::from_file(&definition.model, &file_settings);
    if let Some(name) = strategy {
        settings.strategy = Strategy::from_name(name).map_err(|e| refuse(&e))?;
    }
    settings.allow_jumps = allow_jumps;
    if let Some(rate) = rate {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(PyValueError::new_err(format!(
                "rate {rate} must be a positive number of Hz"
            )));
        }
        settings.controller_period = 1.0 / rate;
    }
    let planned = py
        .detach(|| urkin_planner::plan(&definition, &settings))
        .map_err(|e| refuse(&e))?;
    let samples = &planned.trajectory.samples;
    let n = samples.len();
    let mut t = Vec::with_capacity(n);
    let (mut q, mut qd, mut qdd) = (
        Vec::with_capacity(6 * n),
        Vec::with_capacity(6 * n),
        Vec::with_capacity(6 * n),
    );
    let mut tcp = vec![0.0; 16 * n];
    let mut slot = Vec::with_capacity(n);
    for (i, s) in samples.iter().enumerate() {
        t.push(s.t);
        q.extend_from_slice(&s.q);
        qd.extend_from_slice(&s.qd);
        qdd.extend_from_slice(&s.qdd);
        crate::robot::write_matrix(&s.tcp, &mut tcp[16 * i..16 * i + 16]);
        slot.push(s.slot as i8);
    }
    let report = serde_json::to_string(&planned.report)
        .map_err(|e| PyValueError::new_err(format!("plan report: {e}")))?;
    let report = py.import("json")?.call_method1("loads", (report,))?;
    Ok(Plan {
        t: output(py, &[n], &[], t)?,
        q: output(py, &[n], &[6], q)?,
        qd: output(py, &[n], &[6], qd)?,
        qdd: output(py, &[n], &[6], qdd)?,
        tcp: output(py, &[n], &[4, 4], tcp)?,
        slot: output(py, &[n], &[], slot)?,
        period: planned.trajectory.period,
        report: report.unbind(),
        robot: Py::new(
            py,
            Robot {
                model: planned.model.clone(),
            },
        )?,
    })
}

/// A planned trajectory at the controller rate, starting and ending at rest.
#[pyclass(frozen, module = "urkin")]
pub struct Plan {
    /// Sample times (N,), s, from 0 at the controller period.
    #[pyo3(get)]
    t: Py<PyAny>,
    /// Joint positions (N, 6), rad, continuous windings.
    #[pyo3(get)]
    q: Py<PyAny>,
    /// Joint velocities (N, 6), rad/s.
    #[pyo3(get)]
    qd: Py<PyAny>,
    /// Joint accelerations (N, 6), rad/s^2.
    #[pyo3(get)]
    qdd: Py<PyAny>,
    /// TCP poses in the world frame (N, 4, 4), m: FK of `q`.
    #[pyo3(get)]
    tcp: Py<PyAny>,
    /// The IK slot of the path sample each sample is interpolated from (N,), int8.
    #[pyo3(get)]
    slot: Py<PyAny>,
    /// The controller period, s.
    #[pyo3(get)]
    period: f64,
    /// The plan report, as `urkin plan --json` prints it.
    #[pyo3(get)]
    report: Py<PyAny>,
    /// The robot planned for, with the path's tool.
    #[pyo3(get)]
    robot: Py<Robot>,
}

#[pymethods]
impl Plan {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Plan({} samples at {} s)",
            self.t.bind(py).len()?,
            self.period
        ))
    }
}
