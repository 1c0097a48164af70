//! Where a run's resumable state lives in its output file: the group `/checkpoint` with two
//! slots, `/checkpoint/slot_0` and `/checkpoint/slot_1` (1-D u8 datasets, chunked), written
//! in turn. Each slot holds one framed state:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `DWCKPT` and the format version as two bytes (`\0\x02` for format 2) |
//! | 8 | sequence number (u64 little-endian; 0 for the first checkpoint of a run, then +1) |
//! | 8 | payload length n |
//! | n | payload ([`crate::checkpoint`]) |
//! | 8 | FNV-1a 64 checksum of everything before it |
//!
//! A new checkpoint goes into the slot the latest one is *not* in, so the latest complete
//! state is never written over. A write that is killed half-way leaves a slot whose length,
//! magic or checksum does not match; the reader takes the valid slot with the highest
//! sequence number. The group's attributes `format` (`driftwood checkpoint`) and
//! `format_version` (u32) name the layout.
use super::hdf5::refuse_if_locked;
use super::{OutputWriter, LAYOUT_VERSION};
use crate::error::{Error, Result};
use ::hdf5 as h5;
use h5::types::VarLenUnicode;
use h5::Extent;
use std::path::Path;

/// Version of the checkpoint format (the frame and the payload); bump it when either changes.
pub(crate) const CHECKPOINT_VERSION: u16 = 2;
const MAGIC: &[u8; 6] = b"DWCKPT";
const GROUP: &str = "checkpoint";
const SLOTS: [&str; 2] = ["slot_0", "slot_1"];
const CHUNK_BYTES: usize = 1 << 16;

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The framed bytes of one checkpoint (module docs).
pub(crate) fn frame(sequence: u64, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + 32);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&CHECKPOINT_VERSION.to_be_bytes());
    out.extend_from_slice(&sequence.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let sum = fnv1a(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// What a slot holds: `Ok((sequence, payload))` for a complete frame of this version;
/// `Err(Some(v))` for a complete frame of another version v; `Err(None)` for a torn or empty
/// slot.
fn unframe(bytes: &[u8]) -> std::result::Result<(u64, &[u8]), Option<u16>> {
    if bytes.len() < 32 || &bytes[..6] != MAGIC {
        return Err(None);
    }
    let u = |k: usize| u64::from_le_bytes(bytes[k..k + 8].try_into().expect("8 bytes"));
    let n = u(16) as usize;
    if bytes.len() != n.saturating_add(32) || fnv1a(&bytes[..24 + n]) != u(24 + n) {
        return Err(None);
    }
    let version = u16::from_be_bytes([bytes[6], bytes[7]]);
    if version != CHECKPOINT_VERSION {
        return Err(Some(version));
    }
    Ok((u(8), &bytes[24..24 + n]))
}

impl OutputWriter {
    /// Writes one checkpoint into the slot `sequence % 2`, then flushes the file. The other
    /// slot, which holds the checkpoint before it, is not touched.
    pub(crate) fn write_checkpoint(&mut self, sequence: u64, payload: &[u8]) -> Result<()> {
        let path = self.path().to_path_buf();
        let err = |what: &str, e: h5::Error| Error::Output {
            path: path.clone(),
            message: format!("{what}: {e}"),
        };
        let file = self.h5_file();
        let g = if file.link_exists(GROUP) {
            file.group(GROUP)
                .map_err(|e| err("opening /checkpoint", e))?
        } else {
            let g = file
                .create_group(GROUP)
                .map_err(|e| err("creating /checkpoint", e))?;
            let format: VarLenUnicode = "driftwood checkpoint".parse().expect("ASCII, no NUL");
            g.new_attr::<VarLenUnicode>()
                .shape(())
                .create("format")
                .and_then(|a| a.write_scalar(&format))
                .map_err(|e| err("writing /checkpoint/format", e))?;
            g.new_attr::<u32>()
                .shape(())
                .create("format_version")
                .and_then(|a| a.write_scalar(&u32::from(CHECKPOINT_VERSION)))
                .map_err(|e| err("writing /checkpoint/format_version", e))?;
            g
        };
        let name = SLOTS[(sequence % 2) as usize];
        let ds = if g.link_exists(name) {
            g.dataset(name)
        } else {
            g.new_dataset::<u8>()
                .shape([Extent::resizable(0)])
                .chunk(CHUNK_BYTES)
                .create(name)
        }
        .map_err(|e| err(&format!("opening /checkpoint/{name}"), e))?;
        let bytes = frame(sequence, payload);
        ds.resize(bytes.len())
            .and_then(|()| ds.write_raw(&bytes))
            .map_err(|e| err(&format!("writing /checkpoint/{name}"), e))?;
        self.flush()
    }
}

/// The latest complete checkpoint of a file, with the scene text the file was made with.
pub(crate) struct Found {
    pub sequence: u64,
    pub payload: Vec<u8>,
    pub scene_text: String,
}

/// Reads the latest complete checkpoint of the output `path`, read-only. Every way the file
/// can be unfit to resume is an `Error::Output` that says what to do; nothing is changed.
pub(crate) fn read_latest(path: &Path) -> Result<Found> {
    let fail = |message: String| Error::Output {
        path: path.to_path_buf(),
        message,
    };
    const FRESH: &str = "run it again without --resume to start over";
    match std::fs::metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(fail(
                "does not exist, so there is no run to resume; run without --resume to start it"
                    .into(),
            ))
        }
        Err(e) => return Err(fail(format!("cannot read the file to resume it: {e}"))),
        Ok(m) if m.is_dir() => return Err(fail("is a directory, not a run file".into())),
        Ok(_) => {}
    }
    refuse_if_locked(path)?;
    let file = h5::File::open(path).map_err(|_| {
        fail("is not an HDF5 file, so not the output of `driftwood run`: nothing to resume".into())
    })?;
    let version = file
        .attr("layout_version")
        .and_then(|a| a.read_scalar::<u32>())
        .map_err(|_| {
            fail(
                "is an HDF5 file but not a driftwood output (it has no root attribute \
                 layout_version): nothing to resume"
                    .into(),
            )
        })?;
    if version != LAYOUT_VERSION {
        return Err(fail(format!(
            "has output layout {version}; this driftwood ({}) resumes layout {LAYOUT_VERSION} only: {FRESH}",
            env!("CARGO_PKG_VERSION")
        )));
    }
    let scene_text = file
        .attr("scene")
        .and_then(|a| a.read_scalar::<VarLenUnicode>())
        .map(|s| s.as_str().to_string())
        .map_err(|_| fail("has no scene attribute: not a file of `driftwood run`".into()))?;
    let g = file.group(GROUP).map_err(|_| {
        fail(format!(
            "has no /checkpoint: it was written by a driftwood without checkpoints, or by \
             Simulation.write (a snapshot); {FRESH}"
        ))
    })?;
    let format_version = g
        .attr("format_version")
        .and_then(|a| a.read_scalar::<u32>())
        .unwrap_or(0);
    if format_version != u32::from(CHECKPOINT_VERSION) {
        return Err(fail(format!(
            "has checkpoint format {format_version}; this driftwood resumes format \
             {CHECKPOINT_VERSION} only: {FRESH}"
        )));
    }
    let mut best: Option<(u64, Vec<u8>)> = None;
    let mut other_version = None;
    for name in SLOTS {
        let Ok(bytes) = g.dataset(name).and_then(|ds| ds.read_raw::<u8>()) else {
            continue;
        };
        match unframe(&bytes) {
            Ok((seq, payload)) => {
                if best.as_ref().is_none_or(|b| seq > b.0) {
                    best = Some((seq, payload.to_vec()));
                }
            }
            Err(v) => other_version = other_version.or(v),
        }
    }
    match (best, other_version) {
        (Some((sequence, payload)), _) => Ok(Found {
            sequence,
            payload,
            scene_text,
        }),
        (None, Some(v)) => Err(fail(format!(
            "has a checkpoint of format {v}; this driftwood resumes format {CHECKPOINT_VERSION} only: {FRESH}"
        ))),
        (None, None) => Err(fail(format!(
            "has no complete checkpoint (the run stopped while writing its first one); {FRESH}"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_torn_or_damaged_frame_is_not_taken() {
        let f = frame(7, b"state");
        assert_eq!(unframe(&f), Ok((7, &b"state"[..])));
        for cut in [0, 10, 31, f.len() - 1] {
            assert_eq!(unframe(&f[..cut]), Err(None), "cut at {cut}");
        }
        let mut bad = f.clone();
        bad[26] ^= 1;
        assert_eq!(unframe(&bad), Err(None));
        let mut longer = f.clone();
        longer.push(0);
        assert_eq!(unframe(&longer), Err(None));
        // a complete frame of another version is told apart from a torn one
        let mut other = f[..f.len() - 8].to_vec();
        other[7] = 9;
        let sum = fnv1a(&other);
        other.extend_from_slice(&sum.to_le_bytes());
        assert_eq!(unframe(&other), Err(Some(9)));
    }
}
