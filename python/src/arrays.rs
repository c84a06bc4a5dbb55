//! Python values in, checked: float arrays of a given shape (float32 or
//! float64, any layout), label sets (names or a bool mask), and float arrays
//! out in the caller's dtype.
//!
//! Copies: a C-contiguous float64 array is read in place; any other layout,
//! and float32 (the arithmetic is float64), is converted once. Outputs are
//! written straight into new numpy arrays when float64.

use std::borrow::Cow;

use hint2_compiler::diagnostic::did_you_mean;
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyString};

use crate::errors::value;

/// The element type of a float array argument (and of the results).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dtype {
    F32,
    F64,
}

/// A float array argument, borrowed from numpy.
pub enum Floats<'py> {
    F64(PyReadonlyArrayDyn<'py, f64>),
    F32(PyReadonlyArrayDyn<'py, f32>),
}

impl Floats<'_> {
    pub fn dtype(&self) -> Dtype {
        match self {
            Floats::F64(_) => Dtype::F64,
            Floats::F32(_) => Dtype::F32,
        }
    }

    pub fn shape(&self) -> &[usize] {
        match self {
            Floats::F64(a) => a.shape(),
            Floats::F32(a) => a.shape(),
        }
    }

    /// The values in C order, as float64: in place when they already are.
    pub fn values(&self) -> Cow<'_, [f64]> {
        match self {
            Floats::F64(a) => match a.as_slice() {
                Ok(s) => Cow::Borrowed(s),
                Err(_) => Cow::Owned(a.as_array().iter().copied().collect()),
            },
            Floats::F32(a) => Cow::Owned(a.as_array().iter().map(|&x| f64::from(x)).collect()),
        }
    }

    /// [`Self::values`], each finite (and in `range` when given), else an
    /// error naming `what` and the index.
    pub fn checked(&self, what: &str, range: Option<(f64, f64)>) -> PyResult<Cow<'_, [f64]>> {
        let v = self.values();
        check_range(what, self.shape(), &v, range)?;
        Ok(v)
    }
}

/// The Python type name of `obj`, for messages.
fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// `what` must be a float32 or float64 numpy array whose shape matches
/// `dims` (`None` = any size; `names` spells the shape for messages, e.g.
/// `[K, N, L]`).
pub fn floats<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
    dims: &[Option<usize>],
    names: &str,
) -> PyResult<Floats<'py>> {
    let py = obj.py();
    let arr = obj.cast::<PyUntypedArray>().map_err(|_| {
        value(format!(
            "{what}: expected a numpy array of shape {names}, got {}",
            type_name(obj)
        ))
    })?;
    let shape = arr.shape();
    let fits = shape.len() == dims.len()
        && shape
            .iter()
            .zip(dims)
            .all(|(&s, d)| d.is_none_or(|d| d == s));
    if !fits {
        let want: Vec<String> = dims
            .iter()
            .map(|d| d.map_or("*".into(), |d| d.to_string()))
            .collect();
        return Err(value(format!(
            "{what}: expected shape {names} = [{}], got {shape:?}",
            want.join(", ")
        )));
    }
    let dt = arr.dtype();
    if dt.is_equiv_to(&numpy::dtype::<f64>(py)) {
        let a = obj.cast::<PyArrayDyn<f64>>()?;
        Ok(Floats::F64(
            a.try_readonly()
                .map_err(|e| value(format!("{what}: {e}")))?,
        ))
    } else if dt.is_equiv_to(&numpy::dtype::<f32>(py)) {
        let a = obj.cast::<PyArrayDyn<f32>>()?;
        Ok(Floats::F32(
            a.try_readonly()
                .map_err(|e| value(format!("{what}: {e}")))?,
        ))
    } else {
        Err(value(format!(
            "{what}: expected dtype float32 or float64, got {}",
            dt.str()
                .map(|s| s.to_string())
                .unwrap_or_else(|_| "?".into())
        )))
    }
}

/// The first non-finite value, or the first outside `[lo, hi]`, as an error
/// naming its index.
pub fn check_range(
    what: &str,
    shape: &[usize],
    values: &[f64],
    range: Option<(f64, f64)>,
) -> PyResult<()> {
    let bad = values
        .iter()
        .position(|&x| !x.is_finite() || range.is_some_and(|(lo, hi)| !(lo..=hi).contains(&x)));
    let Some(i) = bad else { return Ok(()) };
    let mut index = vec![0; shape.len()];
    let mut rest = i;
    for (k, &s) in shape.iter().enumerate().rev() {
        index[k] = rest % s.max(1);
        rest /= s.max(1);
    }
    let at: Vec<String> = index.iter().map(usize::to_string).collect();
    let why = match range {
        Some((lo, hi)) if values[i].is_finite() => format!("outside [{lo}, {hi}]"),
        _ => "not finite".to_string(),
    };
    Err(value(format!(
        "{what}[{}] = {} is {why}",
        at.join(", "),
        values[i]
    )))
}

/// A new array of `shape` in `dtype` from float64 values in C order.
pub fn to_numpy<'py>(
    py: Python<'py>,
    shape: &[usize],
    values: Vec<f64>,
    dtype: Dtype,
) -> PyResult<Bound<'py, PyAny>> {
    let err = |e: numpy::ndarray::ShapeError| value(format!("internal shape error: {e}"));
    Ok(match dtype {
        Dtype::F64 => {
            let a = ArrayD::from_shape_vec(IxDyn(shape), values).map_err(err)?;
            PyArrayDyn::from_owned_array(py, a).into_any()
        }
        Dtype::F32 => {
            let v: Vec<f32> = values.into_iter().map(|x| x as f32).collect();
            let a = ArrayD::from_shape_vec(IxDyn(shape), v).map_err(err)?;
            PyArrayDyn::from_owned_array(py, a).into_any()
        }
    })
}

/// A label set (bit i = `names[i]`) from a set, list or tuple of names, or
/// a bool array or list of bools in label order.
pub fn label_set(obj: &Bound<'_, PyAny>, names: &[String], what: &str) -> PyResult<u64> {
    let listed = || names.join(", ");
    if obj.is_instance_of::<PyString>() {
        return Err(value(format!(
            "{what}: give a set of label names or a bool array in label order ({}), not one string",
            listed()
        )));
    }
    if let Ok(arr) = obj.cast::<PyUntypedArray>() {
        let py = obj.py();
        if !arr.dtype().is_equiv_to(&numpy::dtype::<bool>(py)) || arr.ndim() != 1 {
            return Err(value(format!(
                "{what}: a label array must be 1-D bool of length {} ({}); got dtype {} and shape {:?}",
                names.len(),
                listed(),
                arr.dtype()
                    .str()
                    .map(|s| s.to_string())
                    .unwrap_or_else(|_| "?".into()),
                arr.shape()
            )));
        }
    }
    let items: Vec<Bound<'_, PyAny>> = obj
        .try_iter()
        .map_err(|_| {
            value(format!(
                "{what}: expected a set of label names or a bool array, got {}",
                type_name(obj)
            ))
        })?
        .collect::<PyResult<_>>()?;
    if items.is_empty() {
        return Ok(0);
    }
    // Python's bool, or numpy's (`np.bool_`, what iterating a bool array gives).
    let is_bool = |x: &Bound<'_, PyAny>| {
        x.is_instance_of::<PyBool>()
            || x.get_type()
                .name()
                .is_ok_and(|n| n.to_str().is_ok_and(|n| n == "bool" || n == "bool_"))
    };
    if items.iter().all(is_bool) {
        if items.len() != names.len() {
            return Err(value(format!(
                "{what}: {} bools for {} labels ({})",
                items.len(),
                names.len(),
                listed()
            )));
        }
        let mut bits = 0u64;
        for (i, x) in items.iter().enumerate() {
            if x.is_truthy()? {
                bits |= 1 << i;
            }
        }
        return Ok(bits);
    }
    let mut bits = 0u64;
    for x in &items {
        let name: String = x.extract().map_err(|_| {
            value(format!(
                "{what}: expected label names (str) or bools, got {}",
                type_name(x)
            ))
        })?;
        match names.iter().position(|n| *n == name) {
            Some(i) => bits |= 1 << i,
            None => {
                let hint = did_you_mean(&name, names.iter().map(String::as_str))
                    .map(|s| format!("; did you mean `{s}`?"))
                    .unwrap_or_default();
                let shown: String = name.chars().take(60).collect();
                return Err(value(format!(
                    "{what}: `{shown}` is not a label (the labels are {}){hint}",
                    listed()
                )));
            }
        }
    }
    Ok(bits)
}
