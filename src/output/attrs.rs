//! Scalar attribute helpers shared by the writer and the reader.

use std::str::FromStr;

use hdf5::types::{TypeDescriptor, VarLenAscii, VarLenUnicode};
use hdf5::{Attribute, H5Type, Location};

/// Whether `loc` has an attribute called `name`.
pub(crate) fn has_attr(loc: &Location, name: &str) -> hdf5::Result<bool> {
    Ok(loc.attr_names()?.iter().any(|n| n == name))
}

/// Write a scalar attribute, overwriting it in place if it exists with the same type,
/// or replacing it if it exists with another type or shape.
pub(crate) fn set_scalar_attr<T: H5Type>(
    loc: &Location,
    name: &str,
    value: &T,
) -> hdf5::Result<()> {
    if has_attr(loc, name)? {
        let attr = loc.attr(name)?;
        if attr.is_scalar() && attr.dtype()?.is::<T>() {
            return attr.write_scalar(value);
        }
        drop(attr);
        loc.delete_attr(name)?;
    }
    loc.new_attr::<T>()
        .shape(())
        .create(name)?
        .write_scalar(value)
}

/// Write a variable-length UTF-8 string attribute (see [`set_scalar_attr`]).
pub(crate) fn set_str_attr(loc: &Location, name: &str, value: &str) -> hdf5::Result<()> {
    let value = VarLenUnicode::from_str(value)
        .map_err(|e| hdf5::Error::from(format!("attribute {name:?}: {e}")))?;
    set_scalar_attr(loc, name, &value)
}

/// Read a scalar string attribute (variable-length UTF-8 or ASCII).
pub(crate) fn read_str_attr(loc: &Location, name: &str) -> hdf5::Result<String> {
    let attr = loc.attr(name)?;
    match attr.dtype()?.to_descriptor()? {
        TypeDescriptor::VarLenUnicode => {
            Ok(attr.read_scalar::<VarLenUnicode>()?.as_str().to_owned())
        }
        TypeDescriptor::VarLenAscii => Ok(attr.read_scalar::<VarLenAscii>()?.as_str().to_owned()),
        other => Err(hdf5::Error::from(format!(
            "attribute {name:?} has type {other}, expected a variable-length string"
        ))),
    }
}

/// Read a scalar numeric attribute as f64.
pub(crate) fn read_f64_attr(loc: &Location, name: &str) -> hdf5::Result<f64> {
    loc.attr(name)?.read_scalar::<f64>()
}

/// Format an attribute's value for display: numbers with Rust's shortest round-trip
/// formatting, strings as they are, arrays as `[a, b, ...]`.
pub(crate) fn format_attr(attr: &Attribute) -> hdf5::Result<String> {
    let desc = attr.dtype()?.to_descriptor()?;
    if attr.is_scalar() {
        return Ok(match desc {
            TypeDescriptor::Float(_) => attr.read_scalar::<f64>()?.to_string(),
            TypeDescriptor::Unsigned(_) => attr.read_scalar::<u64>()?.to_string(),
            TypeDescriptor::Integer(_) => attr.read_scalar::<i64>()?.to_string(),
            TypeDescriptor::Boolean => attr.read_scalar::<bool>()?.to_string(),
            TypeDescriptor::VarLenUnicode => {
                attr.read_scalar::<VarLenUnicode>()?.as_str().to_owned()
            }
            TypeDescriptor::VarLenAscii => attr.read_scalar::<VarLenAscii>()?.as_str().to_owned(),
            other => format!("<value of type {other}>"),
        });
    }
    let items: Vec<String> = match desc {
        TypeDescriptor::Float(_) => attr.read_raw::<f64>()?.iter().map(f64::to_string).collect(),
        TypeDescriptor::Unsigned(_) => attr.read_raw::<u64>()?.iter().map(u64::to_string).collect(),
        TypeDescriptor::Integer(_) => attr.read_raw::<i64>()?.iter().map(i64::to_string).collect(),
        TypeDescriptor::VarLenUnicode => attr
            .read_raw::<VarLenUnicode>()?
            .iter()
            .map(|s| s.as_str().to_owned())
            .collect(),
        other => return Ok(format!("<array of type {other}>")),
    };
    Ok(format!("[{}]", items.join(", ")))
}
