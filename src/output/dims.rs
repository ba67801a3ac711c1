//! HDF5 dimension scales (the H5DS high-level API), which netCDF-4 readers (netCDF-C and so
//! MATLAB's `ncread`, netCDF4-python, h5netcdf, xarray) read as named dimensions and
//! coordinate variables.
//!
//! hdf5-metno does not wrap H5DS, so the three calls levee needs are declared here and linked
//! from `libhdf5_hl` (the `hl` feature of hdf5-metno-sys, the same library build hdf5-metno
//! uses). H5DS writes the minimal netCDF-4 form: the scale gets `CLASS = "DIMENSION_SCALE"`
//! and `NAME`, the scale a `REFERENCE_LIST` and the array a `DIMENSION_LIST`; no
//! `_Netcdf4Dimid` is needed.

use std::ffi::CString;
use std::os::raw::{c_char, c_uint};

use hdf5::Dataset;
use hdf5_sys::h5::herr_t;
#[cfg(test)]
use hdf5_sys::h5::htri_t;
use hdf5_sys::h5i::hid_t;

extern "C" {
    fn H5DSset_scale(dsid: hid_t, dimname: *const c_char) -> herr_t;
    fn H5DSattach_scale(did: hid_t, dsid: hid_t, idx: c_uint) -> herr_t;
    #[cfg(test)]
    fn H5DSis_attached(did: hid_t, dsid: hid_t, idx: c_uint) -> htri_t;
}

/// Make `ds` (one-dimensional) the dimension scale of the dimension called `name`.
pub(crate) fn set_scale(ds: &Dataset, name: &str) -> hdf5::Result<()> {
    let name = CString::new(name).map_err(|e| hdf5::Error::from(e.to_string()))?;
    // SAFETY: `ds` is a live dataset id and `name` a NUL-terminated string that outlives
    // the call; all HDF5 calls go through hdf5-metno's library lock.
    hdf5::sync::sync(|| hdf5::h5check(unsafe { H5DSset_scale(ds.id(), name.as_ptr()) }))?;
    Ok(())
}

/// Attach the dimension scale `scale` to dimension `dim` (0 = slowest) of `ds`.
pub(crate) fn attach(ds: &Dataset, scale: &Dataset, dim: usize) -> hdf5::Result<()> {
    let idx = c_uint::try_from(dim).map_err(|e| hdf5::Error::from(e.to_string()))?;
    // SAFETY: both ids are live datasets; see `set_scale`.
    hdf5::sync::sync(|| hdf5::h5check(unsafe { H5DSattach_scale(ds.id(), scale.id(), idx) }))?;
    Ok(())
}

#[cfg(test)]
/// Whether the dimension scale `scale` is attached to dimension `dim` of `ds`.
pub(crate) fn is_attached(ds: &Dataset, scale: &Dataset, dim: usize) -> hdf5::Result<bool> {
    let idx = c_uint::try_from(dim).map_err(|e| hdf5::Error::from(e.to_string()))?;
    // SAFETY: both ids are live datasets; see `set_scale`.
    let r =
        hdf5::sync::sync(|| hdf5::h5check(unsafe { H5DSis_attached(ds.id(), scale.id(), idx) }))?;
    Ok(r > 0)
}

/// Attach `scales[k]` to dimension `k` of `ds`, for every `k`.
pub(crate) fn attach_all(ds: &Dataset, scales: &[&Dataset]) -> hdf5::Result<()> {
    for (k, scale) in scales.iter().enumerate() {
        attach(ds, scale, k)?;
    }
    Ok(())
}
