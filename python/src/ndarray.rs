//! Fresh numpy arrays from Rust through numpy's C API: the two entries of its function table this
//! module needs (`PyArray_Type`, `PyArray_New`), without the `numpy` crate (see Cargo.toml: its
//! dependencies would make CI compile the physics crates a second time).
//!
//! The table's layout is numpy's ABI, stable across numpy 1.x and 2.x: `PyArray_Type` at index 2,
//! `PyArray_New` at 93, and an array object's data pointer the first field after the object
//! header. Arrays are allocated by numpy and filled here, so each call returns memory no other
//! observation shares.

use pyo3::exceptions::PyRuntimeError;
use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use std::os::raw::{c_int, c_void};

/// `PyArray_New(subtype, nd, dims, type_num, strides, data, itemsize, flags, obj)`.
type PyArrayNew = unsafe extern "C" fn(
    *mut ffi::PyTypeObject,
    c_int,
    *const ffi::Py_intptr_t,
    c_int,
    *const ffi::Py_intptr_t,
    *mut c_void,
    c_int,
    c_int,
    *mut ffi::PyObject,
) -> *mut ffi::PyObject;

/// The start of numpy's `PyArrayObject_fields`.
#[repr(C)]
struct ArrayHead {
    ob_base: ffi::PyObject,
    data: *mut u8,
}

/// The resolved API and the dtype numbers of the element types used.
struct Api {
    array_type: *mut ffi::PyTypeObject,
    new: PyArrayNew,
    type_nums: [c_int; 6],
    object_num: c_int,
}

// SAFETY: the pointers are into numpy's module, which stays loaded for the interpreter's life;
// they are only used with the GIL held (every caller has a `Python` token).
unsafe impl Send for Api {}
unsafe impl Sync for Api {}

static API: PyOnceLock<Api> = PyOnceLock::new();

/// Element types of the arrays made here.
pub trait Element: Copy {
    /// Index into [`Api::type_nums`].
    const SLOT: usize;
    /// The numpy dtype name.
    const DTYPE: &'static str;
}

impl Element for i64 {
    const SLOT: usize = 0;
    const DTYPE: &'static str = "int64";
}
impl Element for i8 {
    const SLOT: usize = 1;
    const DTYPE: &'static str = "int8";
}
impl Element for f32 {
    const SLOT: usize = 2;
    const DTYPE: &'static str = "float32";
}
impl Element for f64 {
    const SLOT: usize = 3;
    const DTYPE: &'static str = "float64";
}
impl Element for u8 {
    const SLOT: usize = 5;
    const DTYPE: &'static str = "uint8";
}
// Rust's bool is one byte holding 0 or 1, as numpy's is.
impl Element for bool {
    const SLOT: usize = 4;
    const DTYPE: &'static str = "bool";
}

fn api(py: Python<'_>) -> PyResult<&'static Api> {
    API.get_or_try_init(py, || {
        // numpy 2 moved the module; 1.x keeps the old name.
        let module = py
            .import("numpy._core._multiarray_umath")
            .or_else(|_| py.import("numpy.core._multiarray_umath"))?;
        let capsule = module.getattr("_ARRAY_API")?;
        // SAFETY: `_ARRAY_API` is numpy's unnamed capsule holding its function table.
        let table = unsafe { ffi::PyCapsule_GetPointer(capsule.as_ptr(), std::ptr::null()) }
            as *const *mut c_void;
        if table.is_null() {
            return Err(PyErr::take(py).unwrap_or_else(|| {
                PyRuntimeError::new_err("numpy's C API capsule holds no table")
            }));
        }
        let np = py.import("numpy")?;
        let num = |name: &str| -> PyResult<c_int> {
            np.getattr("dtype")?
                .call1((name,))?
                .getattr("num")?
                .extract()
        };
        // SAFETY: indices 2 and 93 of numpy's ABI-stable table (see the module doc).
        let (array_type, new) = unsafe {
            (
                *table.add(2) as *mut ffi::PyTypeObject,
                std::mem::transmute::<*mut c_void, PyArrayNew>(*table.add(93)),
            )
        };
        Ok(Api {
            array_type,
            new,
            type_nums: [
                num(i64::DTYPE)?,
                num(i8::DTYPE)?,
                num(f32::DTYPE)?,
                num(f64::DTYPE)?,
                num(bool::DTYPE)?,
                num(u8::DTYPE)?,
            ],
            object_num: num("object")?,
        })
    })
}

/// A fresh C-ordered array of shape `dims` holding `values` (row-major; the length must be the
/// product of `dims`).
pub fn array<'py, T: Element>(
    py: Python<'py>,
    dims: &[usize],
    values: &[T],
) -> PyResult<Bound<'py, PyAny>> {
    let len: usize = dims.iter().product();
    if len != values.len() {
        return Err(PyRuntimeError::new_err(format!(
            "internal: {} values for an array of shape {dims:?}",
            values.len()
        )));
    }
    let api = api(py)?;
    let shape: Vec<ffi::Py_intptr_t> = dims.iter().map(|d| *d as ffi::Py_intptr_t).collect();
    // SAFETY: numpy allocates a C-contiguous array of `len` elements of T's dtype (data and
    // strides null, flags 0); on success its data pointer has room for exactly `values`.
    unsafe {
        let obj = (api.new)(
            api.array_type,
            shape.len() as c_int,
            shape.as_ptr(),
            api.type_nums[T::SLOT],
            std::ptr::null(),
            std::ptr::null_mut(),
            0,
            0,
            std::ptr::null_mut(),
        );
        let obj = Bound::from_owned_ptr_or_err(py, obj)?;
        let data = (*(obj.as_ptr() as *mut ArrayHead)).data as *mut T;
        if len > 0 {
            std::ptr::copy_nonoverlapping(values.as_ptr(), data, len);
        }
        Ok(obj)
    }
}

/// A fresh 1-D object array holding `items` (each slot a new reference).
pub fn objects<'py>(py: Python<'py>, items: Vec<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
    let api = api(py)?;
    let shape = [items.len() as ffi::Py_intptr_t];
    // SAFETY: numpy allocates `items.len()` object slots and zeroes them (object dtypes need
    // initialisation), so each slot is empty and takes over one reference without releasing any.
    unsafe {
        let obj = (api.new)(
            api.array_type,
            1,
            shape.as_ptr(),
            api.object_num,
            std::ptr::null(),
            std::ptr::null_mut(),
            0,
            0,
            std::ptr::null_mut(),
        );
        let obj = Bound::from_owned_ptr_or_err(py, obj)?;
        let data = (*(obj.as_ptr() as *mut ArrayHead)).data as *mut *mut ffi::PyObject;
        for (i, item) in items.into_iter().enumerate() {
            *data.add(i) = item.into_ptr();
        }
        Ok(obj)
    }
}

/// A fresh 1-D array.
pub fn vector<'py, T: Element>(py: Python<'py>, values: &[T]) -> PyResult<Bound<'py, PyAny>> {
    array(py, &[values.len()], values)
}
