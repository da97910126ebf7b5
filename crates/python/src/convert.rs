//! Python values to Rust and back: joint vectors, poses and JSON, with the errors a
//! caller can act on (which argument, the shape or type expected, the shape given).

use crate::InputError;
use loadplan_robot::{Isometry, Robot, nalgebra as na};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyString;

/// `value` as a float64 array of any shape: a float64 ndarray as it is, anything else
/// through `numpy.asarray(value, dtype=float64)`. A value numpy cannot read as numbers
/// is a `TypeError` naming `what`.
fn float_array<'py>(
    value: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(array) = value.cast::<PyArrayDyn<f64>>() {
        return Ok(array.clone());
    }
    let py = value.py();
    let numpy = py.import("numpy")?;
    let float64 = numpy.getattr("float64")?;
    let converted = numpy
        .call_method1("asarray", (value, float64))
        .map_err(|e| {
            PyTypeError::new_err(format!(
                "{what}: expected numbers (a float64 array or a sequence of numbers), got {}: {e}",
                type_name(value)
            ))
        })?;
    Ok(converted.cast_into::<PyArrayDyn<f64>>()?)
}

fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map_or_else(|_| "an object".into(), |n| n.to_string())
}

/// A shape as Python writes it: `(6,)`, `(4, 4)`, `()`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The values of `array` in row-major order, each finite.
fn finite_values(array: &Bound<'_, PyArrayDyn<f64>>, what: &str) -> PyResult<Vec<f64>> {
    let readonly = array
        .try_readonly()
        .map_err(|e| InputError::new_err(format!("{what}: the array cannot be read now: {e}")))?;
    let values = match readonly.as_slice() {
        Ok(contiguous) => contiguous.to_vec(),
        Err(_) => readonly.as_array().iter().copied().collect(),
    };
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(InputError::new_err(format!(
            "{what}: value {i} is {}; give finite numbers",
            values[i]
        )));
    }
    Ok(values)
}

/// A joint vector of `robot`: a sequence or 1-D array of one finite number per active
/// joint.
pub fn vector(value: &Bound<'_, PyAny>, what: &str, robot: &Robot) -> PyResult<Vec<f64>> {
    let array = float_array(value, what)?;
    let n = robot.dof();
    if array.ndim() != 1 || array.len() != n {
        return Err(InputError::new_err(format!(
            "{what}: expected shape ({n},), one value per joint ({}), got shape {}",
            robot.active_joint_names().join(", "),
            shape_text(array.shape())
        )));
    }
    finite_values(&array, what)
}

/// A batch of joint vectors of `robot`: an `(N, n)` array, one row per configuration;
/// its values row after row, and `N`.
pub fn matrix(value: &Bound<'_, PyAny>, what: &str, robot: &Robot) -> PyResult<(Vec<f64>, usize)> {
    let array = float_array(value, what)?;
    let n = robot.dof();
    if array.ndim() != 2 || array.shape()[1] != n {
        return Err(InputError::new_err(format!(
            "{what}: expected shape (N, {n}), one row per configuration and one column per joint ({}), got shape {}",
            robot.active_joint_names().join(", "),
            shape_text(array.shape())
        )));
    }
    Ok((finite_values(&array, what)?, array.shape()[0]))
}

/// A pose `T_a_b` from a 4x4 homogeneous matrix (a rotation within 1e-6 of orthonormal,
/// bottom row `[0, 0, 0, 1]`) or seven numbers `[x, y, z, qx, qy, qz, qw]` (metres; a unit
/// quaternion within 1e-6, scalar last).
pub fn pose(value: &Bound<'_, PyAny>, what: &str) -> PyResult<Isometry> {
    let array = float_array(value, what)?;
    let read: Reader = match array.shape() {
        [7] => pose_from_seven,
        [4, 4] => pose_from_matrix,
        shape => {
            return Err(InputError::new_err(format!(
                "{what}: expected a 4x4 homogeneous matrix or [x, y, z, qx, qy, qz, qw], got shape {}",
                shape_text(shape)
            )));
        }
    };
    read(&finite_values(&array, what)?).map_err(|m| InputError::new_err(format!("{what}: {m}")))
}

/// Reads one pose from its values, or says what is wrong with them.
type Reader = fn(&[f64]) -> Result<Isometry, String>;

/// A batch of poses: an `(N, 4, 4)` array or an `(N, 7)` array of `[x, y, z, qx, qy, qz, qw]`.
pub fn poses(value: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Isometry>> {
    let array = float_array(value, what)?;
    let shape = array.shape().to_vec();
    let (size, one): (usize, Reader) = match shape.as_slice() {
        [_, 7] => (7, pose_from_seven),
        [_, 4, 4] => (16, pose_from_matrix),
        _ => {
            return Err(InputError::new_err(format!(
                "{what}: expected shape (N, 4, 4) or (N, 7) ([x, y, z, qx, qy, qz, qw] rows), got shape {}",
                shape_text(&shape)
            )));
        }
    };
    finite_values(&array, what)?
        .chunks(size)
        .enumerate()
        .map(|(i, v)| one(v).map_err(|m| InputError::new_err(format!("{what}[{i}]: {m}"))))
        .collect()
}

/// `[x, y, z, qx, qy, qz, qw]` as a pose, or what is wrong with it.
fn pose_from_seven(v: &[f64]) -> Result<Isometry, String> {
    let (x, y, z, qx, qy, qz, qw) = (v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
    let norm = (qx * qx + qy * qy + qz * qz + qw * qw).sqrt();
    if (norm - 1.0).abs() > 1e-6 {
        return Err(format!(
            "the quaternion [{qx}, {qy}, {qz}, {qw}] has norm {norm}: give a unit quaternion, scalar last (x, y, z, w)"
        ));
    }
    let q = na::UnitQuaternion::from_quaternion(na::Quaternion::new(qw, qx, qy, qz));
    Ok(Isometry::from_parts(na::Translation3::new(x, y, z), q))
}

/// A row-major 4x4 homogeneous matrix as a pose, or what is wrong with it.
fn pose_from_matrix(v: &[f64]) -> Result<Isometry, String> {
    if v[12..] != [0.0, 0.0, 0.0, 1.0] {
        return Err(format!(
            "the bottom row is {:?}, not [0, 0, 0, 1]",
            &v[12..]
        ));
    }
    let r = na::Matrix3::new(v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]);
    let error = (r.transpose() * r - na::Matrix3::identity()).amax();
    if error > 1e-6 || r.determinant() < 0.0 {
        return Err(format!(
            "the upper-left 3x3 block is not a rotation (R^T R differs from I by {error:.1e}, det {:.6})",
            r.determinant()
        ));
    }
    let rotation =
        na::UnitQuaternion::from_rotation_matrix(&na::Rotation3::from_matrix_unchecked(r));
    Ok(Isometry::from_parts(
        na::Translation3::new(v[3], v[7], v[11]),
        rotation,
    ))
}

/// `pose` as a 4x4 homogeneous matrix, row-major.
pub fn matrix_of(pose: &Isometry) -> [f64; 16] {
    let m = pose.to_homogeneous();
    std::array::from_fn(|k| m[(k / 4, k % 4)])
}

/// A row-major 4x4 matrix as a numpy array.
pub fn matrix_array<'py>(py: Python<'py>, m: [f64; 16]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_vec((4, 4), m.to_vec())
        .expect("16 values make a 4x4 array")
        .into_pyarray(py)
}

/// `pose` as a 4x4 numpy array.
pub fn pose_array<'py>(py: Python<'py>, pose: &Isometry) -> Bound<'py, PyArray2<f64>> {
    matrix_array(py, matrix_of(pose))
}

/// `values`, row after row, as a `(rows, columns)` numpy array (without a copy).
pub fn rows_array(
    py: Python<'_>,
    values: Vec<f64>,
    rows: usize,
    columns: usize,
) -> Bound<'_, PyArray2<f64>> {
    Array2::from_shape_vec((rows, columns), values)
        .expect("rows x columns values")
        .into_pyarray(py)
}

/// A value that serializes to JSON, as the Python object `json.loads` makes of it (dicts,
/// lists, floats, strings, None): the same layout as the command line's `--json` output.
pub fn json_object<'py, T: serde::Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).expect("output types serialize");
    py.import("json")?
        .call_method1("loads", (PyString::new(py, &text),))
}
