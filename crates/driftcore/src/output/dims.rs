//! The netCDF-4 view of the output: HDF5 dimension scales, written as the attributes the HDF5
//! Dimension Scale specification defines (what `H5DSset_scale` / `H5DSattach_scale` of the
//! high-level library write; the bundled HDF5 is built without that library):
//!
//! - a *scale* is a 1-D dataset with `CLASS = "DIMENSION_SCALE"` and `NAME` (fixed-length
//!   ASCII strings) and `REFERENCE_LIST`, a compound `{dataset: object reference, dimension:
//!   int32}` per dataset attached to it;
//! - a dataset attached to scales has `DIMENSION_LIST`, one variable-length array of object
//!   references per axis.
//!
//! netCDF-4 readers (h5netcdf, netCDF-C, and through them xarray) name a dimension after its
//! scale dataset. A scale whose `NAME` starts with [`NOT_A_VARIABLE`] is a bare dimension
//! (an index without coordinate values, like `i` and `j`); any other scale is also the
//! coordinate variable of its dimension (like `/flow/time`). Dimensions in the root group are
//! visible in every group, so the cell and node dimensions live there and `/grid` and `/flow`
//! share them.

use ::hdf5 as h5;
use h5::types::{FixedAscii, VarLenArray};
use h5::{Dataset, Group, ObjectReference1};

/// The `NAME` netCDF-4 gives a dimension that has no coordinate variable (followed by its
/// length in ten columns).
pub(super) const NOT_A_VARIABLE: &str = "This is a netCDF dimension but not a netCDF variable.";

/// One entry of a scale's `REFERENCE_LIST`, in the layout `H5DSattach_scale` writes.
#[derive(Clone, Copy, h5::H5Type)]
#[repr(C)]
pub(super) struct Attachment {
    pub(super) dataset: ObjectReference1,
    pub(super) dimension: i32,
}

/// A fixed-length, null-terminated ASCII string attribute, as H5DS writes `CLASS` and `NAME`.
fn fixed_ascii_attr(loc: &h5::Location, name: &str, text: &str) -> h5::Result<()> {
    let value = FixedAscii::<80>::from_ascii(text.as_bytes())
        .map_err(|e| h5::Error::from(format!("{name} = {text:?}: {e}")))?;
    let attr = loc.new_attr::<FixedAscii<80>>().shape(()).create(name)?;
    attr.write_scalar(&value)
}

/// Makes `ds` (1-D) a dimension scale named after the dataset, so that it is the coordinate
/// variable of its dimension.
pub(super) fn make_coordinate(ds: &Dataset) -> h5::Result<()> {
    let name = ds.name();
    let short = name.rsplit('/').next().unwrap_or(&name);
    fixed_ascii_attr(ds, "CLASS", "DIMENSION_SCALE")?;
    fixed_ascii_attr(ds, "NAME", short)
}

/// Creates the bare dimension `name` of length `len` in `g` (a scale without coordinate
/// values; no storage is allocated). `units` "1" and `long_name` describe it to HDF5 readers.
pub(super) fn create_dimension(
    g: &Group,
    name: &str,
    len: usize,
    long: &str,
) -> h5::Result<Dataset> {
    let ds = g.new_dataset::<f32>().shape(len).create(name)?;
    fixed_ascii_attr(&ds, "CLASS", "DIMENSION_SCALE")?;
    fixed_ascii_attr(&ds, "NAME", &format!("{NOT_A_VARIABLE}{len:10}"))?;
    for (key, text) in [("units", "1"), ("long_name", long)] {
        let value: h5::types::VarLenUnicode =
            text.parse().map_err(|e| h5::Error::from(format!("{e}")))?;
        ds.new_attr::<h5::types::VarLenUnicode>()
            .shape(())
            .create(key)?
            .write_scalar(&value)?;
    }
    Ok(ds)
}

/// Attaches `scales[k]` to axis `k` of `ds` (one scale per axis): writes `DIMENSION_LIST` on
/// `ds` and adds `ds` to each scale's `REFERENCE_LIST`.
pub(super) fn attach(file: &h5::File, ds: &Dataset, scales: &[&Dataset]) -> h5::Result<()> {
    if scales.len() != ds.ndim() {
        return Err(format!(
            "{}: {} dimension scales for {} axes",
            ds.name(),
            scales.len(),
            ds.ndim()
        )
        .into());
    }
    let me: ObjectReference1 = file.reference(&ds.name())?;
    let list: Vec<VarLenArray<ObjectReference1>> = scales
        .iter()
        .map(|s| {
            file.reference::<ObjectReference1>(&s.name())
                .map(|r| VarLenArray::from_slice(&[r]))
        })
        .collect::<h5::Result<_>>()?;
    ds.new_attr::<VarLenArray<ObjectReference1>>()
        .shape(list.len())
        .create("DIMENSION_LIST")?
        .write_raw(&list)?;
    for (axis, scale) in scales.iter().enumerate() {
        let mut refs: Vec<Attachment> = match scale.attr("REFERENCE_LIST") {
            Ok(a) => {
                let old = a.read_raw::<Attachment>()?;
                drop(a);
                scale.delete_attr("REFERENCE_LIST")?;
                old
            }
            Err(_) => Vec::new(),
        };
        refs.push(Attachment {
            dataset: me,
            dimension: axis as i32,
        });
        scale
            .new_attr::<Attachment>()
            .shape(refs.len())
            .create("REFERENCE_LIST")?
            .write_raw(&refs)?;
    }
    Ok(())
}
