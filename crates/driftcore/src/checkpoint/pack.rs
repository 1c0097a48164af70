//! The byte form of a checkpoint: little-endian numbers, f64 as their bit patterns (so a
//! value reads back to the same bits, NaN payloads and −0 included), lengths as u64, and a
//! named tag before each part so that a state written by another program version fails with
//! the name of the part instead of reading garbage.
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Builds the bytes of a checkpoint.
#[derive(Default)]
pub(crate) struct Pack {
    pub buf: Vec<u8>,
}

impl Pack {
    pub(crate) fn tag(&mut self, name: &str) {
        self.u64(name.len() as u64);
        self.buf.extend_from_slice(name.as_bytes());
    }
    pub(crate) fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    pub(crate) fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }
    pub(crate) fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn usize(&mut self, v: usize) {
        self.u64(v as u64);
    }
    pub(crate) fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub(crate) fn f64x2(&mut self, v: [f64; 2]) {
        self.f64(v[0]);
        self.f64(v[1]);
    }
    pub(crate) fn f64s(&mut self, v: &[f64]) {
        self.usize(v.len());
        for &x in v {
            self.f64(x);
        }
    }
    /// A sequence: its length, then `each` of its items.
    pub(crate) fn seq<T>(&mut self, v: &[T], mut each: impl FnMut(&mut Pack, &T)) {
        self.usize(v.len());
        for x in v {
            each(self, x);
        }
    }
}

/// Reads the bytes of a checkpoint back; every read checks that the bytes are there.
pub(crate) struct Unpack<'a> {
    buf: &'a [u8],
    at: usize,
    path: PathBuf,
}

impl<'a> Unpack<'a> {
    pub(crate) fn new(buf: &'a [u8], path: &Path) -> Self {
        Unpack {
            buf,
            at: 0,
            path: path.to_path_buf(),
        }
    }

    /// An error about the checkpoint of this file.
    pub(crate) fn error(&self, message: impl std::fmt::Display) -> Error {
        Error::Output {
            path: self.path.clone(),
            message: format!("the checkpoint cannot be resumed: {message}"),
        }
    }

    fn bytes(&mut self, n: usize) -> Result<&'a [u8]> {
        if self.buf.len() - self.at < n {
            return Err(self.error(format!(
                "it ends at byte {} where {n} more were expected",
                self.buf.len()
            )));
        }
        let s = &self.buf[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }

    pub(crate) fn done(&self) -> Result<()> {
        if self.at != self.buf.len() {
            return Err(self.error(format!(
                "{} bytes are left over after the state",
                self.buf.len() - self.at
            )));
        }
        Ok(())
    }

    pub(crate) fn tag(&mut self, name: &str) -> Result<()> {
        let n = self.u64()?;
        let found = if n as usize == name.len() {
            self.bytes(name.len())?
        } else {
            &[]
        };
        if found != name.as_bytes() {
            return Err(self.error(format!(
                "expected the part `{name}` at byte {}: written by another version of driftwood",
                self.at
            )));
        }
        Ok(())
    }
    pub(crate) fn u8(&mut self) -> Result<u8> {
        Ok(self.bytes(1)?[0])
    }
    pub(crate) fn bool(&mut self) -> Result<bool> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(self.error(format!("a flag is {b}, not 0 or 1"))),
        }
    }
    pub(crate) fn u32(&mut self) -> Result<u32> {
        let b = self.bytes(4)?;
        Ok(u32::from_le_bytes(b.try_into().expect("4 bytes")))
    }
    pub(crate) fn u64(&mut self) -> Result<u64> {
        let b = self.bytes(8)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }
    pub(crate) fn usize(&mut self) -> Result<usize> {
        let v = self.u64()?;
        usize::try_from(v).map_err(|_| self.error(format!("a count {v} does not fit")))
    }
    pub(crate) fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub(crate) fn f64x2(&mut self) -> Result<[f64; 2]> {
        Ok([self.f64()?, self.f64()?])
    }
    /// A length of items of at least `item_bytes` each, checked against the bytes left (so a
    /// damaged length never allocates more than the checkpoint holds).
    fn len(&mut self, item_bytes: usize) -> Result<usize> {
        let n = self.usize()?;
        if n.saturating_mul(item_bytes.max(1)) > self.buf.len() - self.at {
            return Err(self.error(format!(
                "a sequence of {n} items is longer than the rest of the checkpoint"
            )));
        }
        Ok(n)
    }
    pub(crate) fn f64s(&mut self) -> Result<Vec<f64>> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    /// A sequence of items read by `each`, each at least `item_bytes` long.
    pub(crate) fn seq<T>(
        &mut self,
        item_bytes: usize,
        mut each: impl FnMut(&mut Unpack<'a>) -> Result<T>,
    ) -> Result<Vec<T>> {
        let n = self.len(item_bytes)?;
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            out.push(each(self)?);
        }
        Ok(out)
    }
    /// A sequence read into `out`, which must have the same length (a per-cell array).
    pub(crate) fn f64s_into(&mut self, what: &str, out: &mut [f64]) -> Result<()> {
        let v = self.f64s()?;
        self.same_count(&format!("{what} has"), v.len(), out.len(), "values")?;
        out.copy_from_slice(&v);
        Ok(())
    }
    /// An error unless a count of the checkpoint (`found` `items`) is the scene's (`scene`):
    /// "`{what}` `{found}` `{items}`, the scene `{scene}`".
    pub(crate) fn same_count(
        &self,
        what: &str,
        found: usize,
        scene: usize,
        items: &str,
    ) -> Result<()> {
        if found == scene {
            return Ok(());
        }
        Err(self.error(format!("{what} {found} {items}, the scene {scene}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_read_back_bit_for_bit_and_damage_is_an_error() {
        let mut p = Pack::default();
        p.tag("part");
        p.f64(-0.0);
        p.f64(f64::from_bits(0x7ff8_0000_dead_beef));
        p.f64s(&[1.0 / 3.0, 1e-310]);
        p.f64x2([2.5, -1e300]);
        p.seq(&[7u32, 9], |p, &x| p.u32(x));
        p.bool(true);
        let buf = p.buf;
        let mut u = Unpack::new(&buf, Path::new("x.h5"));
        u.tag("part").unwrap();
        assert_eq!(u.f64().unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(u.f64().unwrap().to_bits(), 0x7ff8_0000_dead_beef);
        assert_eq!(u.f64s().unwrap(), vec![1.0 / 3.0, 1e-310]);
        assert_eq!(u.f64x2().unwrap(), [2.5, -1e300]);
        assert_eq!(u.seq(4, |u| u.u32()).unwrap(), vec![7, 9]);
        assert!(u.bool().unwrap());
        u.done().unwrap();
        // a wrong tag, a cut-off buffer and an absurd length are errors, not panics
        let mut u = Unpack::new(&buf, Path::new("x.h5"));
        assert!(u.tag("other").unwrap_err().to_string().contains("`other`"));
        let mut u = Unpack::new(&buf[..20], Path::new("x.h5"));
        u.tag("part").unwrap();
        assert!(u.f64().is_ok() && u.f64().is_err());
        let mut p = Pack::default();
        p.u64(u64::MAX / 2);
        let mut u = Unpack::new(&p.buf, Path::new("x.h5"));
        assert!(u.f64s().unwrap_err().to_string().contains("longer than"));
    }
}
