//! `urkin.Robot`: a robot model and its kinematics on NumPy arrays.

use nalgebra::Isometry3;
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use urkin_kinematics::{
    FlangeBatch, IkSolutions as CoreSolutions, JointCost, Margins, RobotModel, SLOT_COUNT,
    SlotStatus, SolverSettings, WeightedDistance, joint_distance, pose_from_rotation_vector,
    pose_from_row_major, solve_flange, solve_flange_batch,
};

use crate::arrays::{
    Refusal, Rows, chunks, map_items, maybe_detach, new_array, output, read_rows, refusal_error,
    run_chunks, values_of,
};

/// Every slot status, in the order of their codes in `IkSolutions.status`.
pub const STATUSES: [SlotStatus; 8] = [
    SlotStatus::Valid,
    SlotStatus::WristSingular,
    SlotStatus::ElbowSingular,
    SlotStatus::ShoulderSingular,
    SlotStatus::OutOfReach,
    SlotStatus::Unreachable,
    SlotStatus::OutsideLimits,
    SlotStatus::NotConverged,
];

fn status_code(status: SlotStatus) -> u8 {
    STATUSES.iter().position(|s| *s == status).unwrap_or(0) as u8
}

/// The core's error as a `ValueError` with the core's message.
pub fn value_error(error: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(error.to_string())
}

fn settings(profile: &str) -> PyResult<SolverSettings> {
    SolverSettings::profile(profile).map_err(value_error)
}

/// A pose from 16 row-major numbers, as the CLI's `--matrix` reads them.
fn pose_of(values: &[f64]) -> Result<Isometry3<f64>, String> {
    let values: &[f64; 16] = values.try_into().map_err(|_| "a pose needs 16 values")?;
    pose_from_row_major(values).map_err(|e| e.to_string())
}

fn joints_of(values: &[f64]) -> [f64; 6] {
    std::array::from_fn(|j| values[j])
}

/// Row-major values of a rigid transform as a 4x4 homogeneous matrix.
pub fn write_matrix(pose: &Isometry3<f64>, out: &mut [f64]) {
    let m = pose.to_homogeneous();
    for i in 0..4 {
        for j in 0..4 {
            out[4 * i + j] = m[(i, j)];
        }
    }
}

fn matrix_array(py: Python<'_>, pose: &Isometry3<f64>) -> PyResult<Py<PyAny>> {
    let mut values = vec![0.0; 16];
    write_matrix(pose, &mut values);
    output(py, &[], &[4, 4], values)
}

/// A UR/TM-type robot model: DH lengths (m), joint limits (rad, rad/s), joint names, base and
/// tool frames, and for a factory-calibrated arm its exact joint chain. Immutable; `with_tool`
/// and `with_base` return new models.
///
/// Every method takes arrays with any number of leading dimensions and returns arrays with the
/// same leading dimensions. Angles are the controller's (rad), lengths metres, poses 4x4
/// homogeneous matrices of the TCP in the world frame. Lists, integer and float32 arrays are
/// converted to float64, non-contiguous arrays read through their strides; NaN, infinities,
/// wrong shapes and non-rigid matrices raise `ValueError` naming the item, non-numeric dtypes
/// `TypeError`. Batches run without the GIL, on several threads from 2048 items.
#[pyclass(frozen, module = "urkin")]
pub struct Robot {
    pub model: RobotModel,
}

#[pymethods]
impl Robot {
    /// A preset by name (`urkin.presets()` lists them), e.g. `Robot.preset("ur5e")`.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Robot> {
        Ok(Robot {
            model: RobotModel::preset(name).map_err(value_error)?,
        })
    }

    /// A model file, read as the CLI reads one: urkin's TOML model (`.toml`, nominal or with a
    /// `[calibration]` table) or Universal Robots' `default_kinematics.yaml` (`.yaml`, `.yml`,
    /// nominal or factory-calibrated). Raises `FileNotFoundError` for a missing file and
    /// `ValueError` for a malformed one.
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Robot> {
        match urkin_formats::load_model(&path) {
            Ok(model) => Ok(Robot { model }),
            Err(urkin_formats::ModelFileError::Read { source, .. })
                if source.kind() == std::io::ErrorKind::NotFound =>
            {
                Err(PyFileNotFoundError::new_err(format!(
                    "cannot read model file {}: {source}",
                    path.display()
                )))
            }
            Err(e) => Err(value_error(e)),
        }
    }

    /// The model's name (the preset name, or the file's).
    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// `"ur-type-dh"` (closed-form FK and IK) or `"calibrated-chain"` (a calibrated arm).
    #[getter]
    fn geometry(&self) -> &'static str {
        self.model.geometry().name()
    }

    /// DH lengths in metres, `{"d1", "a2", "a3", "d4", "d5", "d6"}`; of a calibrated arm, the
    /// nearby UR-type table that seeds its IK.
    #[getter]
    fn dh<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (name, value) in self.model.dh().named() {
            dict.set_item(name, value)?;
        }
        Ok(dict)
    }

    /// Joint limits: `{"lower": (6,) rad, "upper": (6,) rad, "max_velocity": (6,) rad/s}`.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let limits = self.model.limits();
        six_vectors(
            py,
            [
                ("lower", limits.lower),
                ("upper", limits.upper),
                ("max_velocity", limits.max_velocity),
            ],
        )
    }

    /// The controller's joint names, base to flange.
    #[getter]
    fn joint_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.model.joint_names().iter())
    }

    /// How the controller's angles map to the DH angles, `dh = signs * q + offsets`:
    /// `{"signs": (6,), "offsets": (6,) rad}` (all ones and zeros on Universal Robots' arms).
    #[getter]
    fn joint_map<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let map = self.model.joint_map();
        six_vectors(py, [("signs", map.signs), ("offsets", map.offsets)])
    }

    /// The flange-to-TCP transform, (4, 4), metres.
    #[getter]
    fn tool(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        matrix_array(py, self.model.tool())
    }

    /// The world-to-base transform (the base in the world frame), (4, 4), metres.
    #[getter]
    fn base(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        matrix_array(py, self.model.base())
    }

    /// `L = |a2| + |a3| + |d5|` (m), the length that makes the shoulder margin dimensionless.
    #[getter]
    fn characteristic_length(&self) -> f64 {
        self.model.dh().characteristic_length()
    }

    /// The same robot with the flange-to-TCP transform `tool`: a (4, 4) homogeneous matrix, or
    /// UR's `[x, y, z, rx, ry, rz]` (m, rotation vector in rad) as the CLI's `--tool` takes it.
    fn with_tool(&self, tool: &Bound<'_, PyAny>) -> PyResult<Robot> {
        let frame = frame_argument(tool, "tool")?;
        Ok(Robot {
            model: self.model.clone().with_tool(frame).map_err(value_error)?,
        })
    }

    /// The same robot with the world-to-base transform `base`, given as for `with_tool`.
    fn with_base(&self, base: &Bound<'_, PyAny>) -> PyResult<Robot> {
        let frame = frame_argument(base, "base")?;
        Ok(Robot {
            model: self.model.clone().with_base(frame).map_err(value_error)?,
        })
    }

    /// Forward kinematics: joint angles `q` (..., 6) in rad to TCP poses in the world frame
    /// (..., 4, 4), float64, metres: `base * flange(q) * tool`.
    fn fk(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let rows = read_rows(q, "q", &[6])?;
        map_items(py, "q", &rows, &[4, 4], |q, out: &mut [f64]| {
            let pose = self
                .model
                .forward(&joints_of(q))
                .map_err(|e| e.to_string())?;
            write_matrix(&pose, out);
            Ok(())
        })
    }

    /// Inverse kinematics in eight fixed slots: TCP poses `T` (..., 4, 4) in the world frame
    /// (metres) to an `IkSolutions` with `q` (..., 8, 6) rad, `status` (..., 8) codes into
    /// `urkin.STATUS_NAMES`, `valid` (..., 8), `duplicate_of` (..., 8) and `reachable` (...).
    /// Slot `i` always holds branch `urkin.BRANCH_LABELS[i]`. `profile` is `"default"` or
    /// `"paper"` (the paper's thresholds and angle convention).
    #[pyo3(signature = (T, profile = "default"))]
    #[allow(non_snake_case)]
    fn ik(&self, py: Python<'_>, T: &Bound<'_, PyAny>, profile: &str) -> PyResult<IkSolutions> {
        let settings = settings(profile)?;
        let rows = read_rows(T, "T", &[4, 4])?;
        let n = rows.count();
        let leading = &rows.leading;
        let q = new_array::<f64>(py, leading, &[SLOT_COUNT, 6]);
        let status = new_array::<u8>(py, leading, &[SLOT_COUNT]);
        let duplicate = new_array::<i8>(py, leading, &[SLOT_COUNT]);
        let parts: Vec<IkPart<'_>> = chunks(values_of(&q)?, SLOT_COUNT * 6)
            .into_iter()
            .zip(chunks(values_of(&status)?, SLOT_COUNT))
            .zip(chunks(values_of(&duplicate)?, SLOT_COUNT))
            .map(|((q, status), duplicate)| IkPart {
                q,
                status,
                duplicate,
            })
            .collect();
        let model = &self.model;
        maybe_detach(py, n, || {
            run_chunks(n, parts, |start, part| {
                solve_chunk(model, &settings, &rows, start, part)
            })
        })
        .map_err(|r| refusal_error("T", leading, r))?;
        Ok(IkSolutions {
            q: q.into_any().unbind(),
            status: status.into_any().unbind(),
            duplicate_of: duplicate.into_any().unbind(),
        })
    }

    /// Algorithm 1: all eight slots, then the valid one of least joint motion from `prev`,
    /// `sqrt(sum_i w_i (prev_i - q_i)^2)` (eq 47 with unit weights, the default). `T` is
    /// (..., 4, 4), `prev` (..., 6) or (6,) for all, `weights` (6,) finite and non-negative.
    /// Returns a `Selection` whose `distance` is that weighted distance (rad).
    #[pyo3(signature = (T, prev, weights = None, profile = "default"))]
    #[allow(non_snake_case)]
    fn algorithm1(
        &self,
        py: Python<'_>,
        T: &Bound<'_, PyAny>,
        prev: &Bound<'_, PyAny>,
        weights: Option<&Bound<'_, PyAny>>,
        profile: &str,
    ) -> PyResult<Selection> {
        let weights = match weights {
            Some(w) => weights_argument(w)?,
            None => WeightedDistance::UNIT,
        };
        select(py, &self.model, T, prev, profile, Some(weights))
    }

    /// Algorithm 2: the paper's finite state machine, which computes one solution led by
    /// `prev`. `T` is (..., 4, 4), `prev` (..., 6) or (6,) for all. Returns a `Selection` whose
    /// `distance` is eq 48 from `prev` (rad) and whose `trace` holds the states visited.
    #[pyo3(signature = (T, prev, profile = "default"))]
    #[allow(non_snake_case)]
    fn algorithm2(
        &self,
        py: Python<'_>,
        T: &Bound<'_, PyAny>,
        prev: &Bound<'_, PyAny>,
        profile: &str,
    ) -> PyResult<Selection> {
        select(py, &self.model, T, prev, profile, None)
    }

    /// Singularity margins of joint angles `q` (..., 6), rad: (..., 3), dimensionless in [0, 1],
    /// in the order of `urkin.MARGIN_FAMILIES`: wrist `|s5|`, elbow `|s3|`, shoulder
    /// `|shoulder term| / L`.
    fn margins(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let rows = read_rows(q, "q", &[6])?;
        map_items(py, "q", &rows, &[3], |q, out: &mut [f64]| {
            let q = finite_joints(q)?;
            let m = Margins::of(&self.model, &q);
            out.copy_from_slice(&[m.wrist, m.elbow, m.shoulder]);
            Ok(())
        })
    }

    /// det J (m^3) of joint angles `q` (..., 6), rad, with respect to the controller's angles:
    /// eq 46 in closed form, or the calibrated chain's Jacobian for a calibrated arm. Shape (...).
    fn det_j(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let rows = read_rows(q, "q", &[6])?;
        map_items(py, "q", &rows, &[], |q, out: &mut [f64]| {
            out[0] = Margins::with_det(&self.model, &finite_joints(q)?).1;
            Ok(())
        })
    }

    /// The smallest singular value of the scaled Jacobian (linear rows divided by
    /// `characteristic_length`) at joint angles `q` (..., 6), rad. Shape (...).
    fn sigma_min(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let rows = read_rows(q, "q", &[6])?;
        map_items(py, "q", &rows, &[], |q, out: &mut [f64]| {
            let report = self
                .model
                .singularity_report(&joints_of(q))
                .map_err(|e| e.to_string())?;
            out[0] = report.sigma_min;
            Ok(())
        })
    }

    /// The IK slot (branch) joint angles `q` (..., 6) lie on, from the signs of `s3`, `s5` and
    /// the shoulder term: (...) int8 in 0..8, an index into `urkin.BRANCH_LABELS`.
    fn slot_of(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let rows = read_rows(q, "q", &[6])?;
        map_items(py, "q", &rows, &[], |q, out: &mut [i8]| {
            out[0] = self.model.branch_of(&finite_joints(q)?).slot() as i8;
            Ok(())
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot({:?}, geometry={:?})",
            self.model.name(),
            self.model.geometry().name()
        )
    }
}

/// A dict of named (6,) arrays, one value per joint.
fn six_vectors<'py, const N: usize>(
    py: Python<'py>,
    entries: [(&str, [f64; 6]); N],
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (name, values) in entries {
        dict.set_item(name, output(py, &[], &[6], values.to_vec())?)?;
    }
    Ok(dict)
}

/// A joint vector after the core's finiteness check, with its message.
fn finite_joints(q: &[f64]) -> Result<[f64; 6], String> {
    let q = joints_of(q);
    // The cheap margins skip the core's check; the Jacobian does it, with the core's message.
    for (j, v) in q.iter().enumerate() {
        if !v.is_finite() {
            return Err(urkin_kinematics::KinematicsError::NonFinite {
                what: format!("joint {}", j + 1),
                value: *v,
            }
            .to_string());
        }
    }
    Ok(q)
}

fn frame_argument(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Isometry3<f64>> {
    let rows = read_rows(value, name, &[])?;
    let frame = match rows.leading.as_slice() {
        [4, 4] => pose_of(&rows.values),
        [6] => pose_from_rotation_vector(&joints_of(&rows.values)).map_err(|e| e.to_string()),
        _ => Err(format!(
            "has shape {}; expected (4, 4) or (6,)",
            crate::arrays::shape_text(&rows.leading)
        )),
    };
    frame.map_err(|message| PyValueError::new_err(format!("{name}: {message}")))
}

fn weights_argument(value: &Bound<'_, PyAny>) -> PyResult<WeightedDistance> {
    let rows = read_rows(value, "weights", &[6])?;
    if !rows.leading.is_empty() {
        return Err(PyValueError::new_err(format!(
            "weights has shape {}; expected (6,), one weight per joint",
            crate::arrays::shape_text(&[rows.leading.as_slice(), &[6]].concat())
        )));
    }
    for (j, w) in rows.values.iter().enumerate() {
        if !(w.is_finite() && *w >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "weights: item {} is {w}; a weight must be finite and non-negative",
                j + 1
            )));
        }
    }
    Ok(WeightedDistance {
        weights: joints_of(&rows.values),
    })
}

/// Fewer poses than this are solved one by one: the batched solver's lanes would stay empty.
/// Either way the results are the same, bit for bit.
const BATCH_MIN: usize = 4;

/// One chunk's share of the IK outputs.
struct IkPart<'a> {
    q: &'a mut [f64],
    status: &'a mut [u8],
    duplicate: &'a mut [i8],
}

/// Solves the poses `start ..` of one chunk with the batched solver (bit-identical to
/// `RobotModel::inverse`, pose by pose).
fn solve_chunk(
    model: &RobotModel,
    settings: &SolverSettings,
    rows: &Rows,
    start: usize,
    mut part: IkPart<'_>,
) -> Result<(), Refusal> {
    let count = part.duplicate.len() / SLOT_COUNT;
    let target = |k: usize| {
        let index = start + k;
        pose_of(rows.item(index))
            .and_then(|pose| model.flange_target(&pose).map_err(|e| e.to_string()))
            .map_err(|message| Refusal { index, message })
    };
    if count < BATCH_MIN {
        for k in 0..count {
            write_solutions(&solve_flange(model, &target(k)?, settings), k, &mut part);
        }
        return Ok(());
    }
    let mut targets = FlangeBatch::with_capacity(count);
    for k in 0..count {
        targets.push(&target(k)?);
    }
    let mut solved: Vec<CoreSolutions> = Vec::with_capacity(count);
    solve_flange_batch(model, &targets, settings, &mut solved);
    for (k, solutions) in solved.iter().enumerate() {
        write_solutions(solutions, k, &mut part);
    }
    Ok(())
}

/// Pose `k` of a chunk's outputs.
fn write_solutions(solutions: &CoreSolutions, k: usize, part: &mut IkPart<'_>) {
    for (s, slot) in solutions.slots.iter().enumerate() {
        let at = k * SLOT_COUNT + s;
        part.status[at] = status_code(slot.status);
        part.duplicate[at] = slot.duplicate_of.map_or(-1, |d| d as i8);
        let q = slot.joints.unwrap_or([f64::NAN; 6]);
        part.q[6 * at..6 * at + 6].copy_from_slice(&q);
    }
}

/// The eight IK slots of each pose. Arrays have the leading shape of the poses.
#[pyclass(frozen, module = "urkin")]
pub struct IkSolutions {
    /// Joint angles (..., 8, 6), rad, in `(-pi, pi]` (or as the paper's profile places them);
    /// NaN where a slot's angles are undetermined (unreachable, out of reach, wrist-singular).
    #[pyo3(get)]
    q: Py<PyAny>,
    /// Status codes (..., 8), uint8, indices into `urkin.STATUS_NAMES` (0 = valid).
    #[pyo3(get)]
    status: Py<PyAny>,
    /// The lowest slot each slot coincides with, or -1 (..., 8), int8.
    #[pyo3(get)]
    duplicate_of: Py<PyAny>,
}

#[pymethods]
impl IkSolutions {
    /// Whether each slot is a usable solution (..., 8), bool: `status == 0`.
    #[getter]
    fn valid<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        // Derived on demand: one array fewer to make per call keeps a single pose's IK cheap.
        self.status
            .bind(py)
            .rich_compare(status_code(SlotStatus::Valid), pyo3::basic::CompareOp::Eq)
    }

    /// Whether q1 has a real solution (...), bool; where it has none, every slot is unreachable.
    #[getter]
    fn reachable<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let first = self
            .status
            .bind(py)
            .get_item((pyo3::types::PyEllipsis::get(py), 0))?;
        first.rich_compare(
            status_code(SlotStatus::Unreachable),
            pyo3::basic::CompareOp::Ne,
        )
    }

    /// The status names (..., 8), a NumPy array of str: `STATUS_NAMES[status]`.
    #[getter]
    fn status_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let names = PyTuple::new(py, STATUSES.iter().map(|s| s.name()))?;
        let names = py.import("numpy")?.call_method1("asarray", (names,))?;
        names.get_item(self.status.bind(py))
    }

    /// The branch each slot holds, `urkin.BRANCH_LABELS`: the same for every pose.
    #[getter]
    fn labels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        crate::branch_labels(py)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "IkSolutions(q.shape={})",
            self.q.bind(py).getattr("shape")?.repr()?
        ))
    }
}

/// What Algorithm 1 or 2 chose for each pose. Arrays have the leading shape of the poses.
#[pyclass(frozen, module = "urkin")]
pub struct Selection {
    /// `"alg1"` or `"alg2"`.
    #[pyo3(get)]
    algorithm: &'static str,
    /// Whether a solution was found (...), bool.
    #[pyo3(get)]
    found: Py<PyAny>,
    /// The chosen slot (...), int8, or -1 where none was found.
    #[pyo3(get)]
    slot: Py<PyAny>,
    /// The chosen joints (..., 6), rad, placed relative to `prev`; NaN where none was found.
    #[pyo3(get)]
    q: Py<PyAny>,
    /// Joint motion from `prev` to `q` (...), rad: Algorithm 1's weighted distance, Algorithm
    /// 2's eq 48; NaN where none was found.
    #[pyo3(get)]
    distance: Py<PyAny>,
    /// Angle values computed to make the choice (...), int32.
    #[pyo3(get)]
    angles_computed: Py<PyAny>,
    /// Algorithm 2's states in the order visited (..., L), uint8 state numbers 1, 5, 6, 3, 24,
    /// padded with 0 to the longest trace of the batch; L = 0 for Algorithm 1.
    #[pyo3(get)]
    trace: Py<PyAny>,
    /// States visited (...), int32: the length of each trace (0 for Algorithm 1).
    #[pyo3(get)]
    states_visited: Py<PyAny>,
}

#[pymethods]
impl Selection {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Selection({}, found.shape={})",
            self.algorithm,
            self.found.bind(py).getattr("shape")?.repr()?
        ))
    }
}

/// One chunk's share of a selection's outputs.
struct SelectPart<'a> {
    found: &'a mut [bool],
    slot: &'a mut [i8],
    q: &'a mut [f64],
    distance: &'a mut [f64],
    angles: &'a mut [i32],
    trace: &'a mut [Vec<u8>],
}

/// Algorithm 1 (with `weights`) or Algorithm 2 (`None`) on every pose.
fn select(
    py: Python<'_>,
    model: &RobotModel,
    poses: &Bound<'_, PyAny>,
    prev: &Bound<'_, PyAny>,
    profile: &str,
    weights: Option<WeightedDistance>,
) -> PyResult<Selection> {
    let settings = settings(profile)?;
    let rows = read_rows(poses, "T", &[4, 4])?;
    let prev = read_rows(prev, "prev", &[6])?;
    if !prev.leading.is_empty() && prev.leading != rows.leading {
        return Err(PyValueError::new_err(format!(
            "prev has shape {}; expected (6,) or T's leading shape and 6, {}",
            crate::arrays::shape_text(&[prev.leading.as_slice(), &[6]].concat()),
            crate::arrays::shape_text(&[rows.leading.as_slice(), &[6]].concat())
        )));
    }
    let n = rows.count();
    let leading = &rows.leading;
    let found = new_array::<bool>(py, leading, &[]);
    let slot = new_array::<i8>(py, leading, &[]);
    let q = new_array::<f64>(py, leading, &[6]);
    let distance = new_array::<f64>(py, leading, &[]);
    let angles = new_array::<i32>(py, leading, &[]);
    let mut traces: Vec<Vec<u8>> = vec![Vec::new(); n];
    let parts: Vec<SelectPart<'_>> = chunks(values_of(&found)?, 1)
        .into_iter()
        .zip(chunks(values_of(&slot)?, 1))
        .zip(chunks(values_of(&q)?, 6))
        .zip(chunks(values_of(&distance)?, 1))
        .zip(chunks(values_of(&angles)?, 1))
        .zip(chunks(&mut traces, 1))
        .map(
            |(((((found, slot), q), distance), angles), trace)| SelectPart {
                found,
                slot,
                q,
                distance,
                angles,
                trace,
            },
        )
        .collect();
    let one_prev = prev.leading.is_empty();
    maybe_detach(py, n, || {
        run_chunks(n, parts, |start, part| {
            for k in 0..part.found.len() {
                let index = start + k;
                let previous = joints_of(prev.item(if one_prev { 0 } else { index }));
                let refuse = |message: String| Refusal { index, message };
                let pose = pose_of(rows.item(index)).map_err(refuse)?;
                let outcome = match &weights {
                    Some(cost) => model.select_algorithm1_by(&pose, &previous, &settings, cost),
                    None => model.select_algorithm2(&pose, &previous, &settings),
                }
                .map_err(|e| refuse(e.to_string()))?;
                part.angles[k] = outcome.angles_computed() as i32;
                part.trace[k] = outcome.trace().iter().map(|s| s.number()).collect();
                let chosen = outcome.selected;
                part.found[k] = chosen.is_some();
                part.slot[k] = chosen.map_or(-1, |c| c.slot as i8);
                let joints = chosen.map_or([f64::NAN; 6], |c| c.joints);
                part.q[6 * k..6 * k + 6].copy_from_slice(&joints);
                part.distance[k] = match (&weights, chosen) {
                    (_, None) => f64::NAN,
                    (Some(cost), Some(_)) => cost.cost(&previous, &joints),
                    (None, Some(_)) => joint_distance(&previous, &joints),
                };
            }
            Ok(())
        })
    })
    .map_err(|r| refusal_error("T", leading, r))?;
    let width = traces.iter().map(Vec::len).max().unwrap_or(0);
    let mut trace = vec![0u8; n * width];
    let mut visited = vec![0i32; n];
    for (i, states) in traces.iter().enumerate() {
        trace[i * width..i * width + states.len()].copy_from_slice(states);
        visited[i] = states.len() as i32;
    }
    Ok(Selection {
        algorithm: if weights.is_some() { "alg1" } else { "alg2" },
        found: found.into_any().unbind(),
        slot: slot.into_any().unbind(),
        q: q.into_any().unbind(),
        distance: distance.into_any().unbind(),
        angles_computed: angles.into_any().unbind(),
        trace: output(py, leading, &[width], trace)?,
        states_visited: output(py, leading, &[], visited)?,
    })
}
