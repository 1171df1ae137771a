//! Stable hashes: FNV-1a for the fingerprints of maps and run parameters, and the checksum of a whole
//! file (its length and XXH3-64), by which a reader knows a file for the one rgoal wrote.

use std::hash::Hasher as _;
use std::io::Read;
use std::path::Path;

use serde::{Deserialize, Serialize};

/// The 64-bit FNV-1a hash, used for stable fingerprints of maps and parameters (unlike `std`'s hasher it
/// is the same in every Rust version and on every platform).
#[derive(Clone, Debug)]
pub(crate) struct Fnv1a(u64);

impl Fnv1a {
    pub(crate) fn new() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }

    pub(crate) fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01B3);
        }
    }

    pub(crate) fn write_u64(&mut self, v: u64) {
        self.write(&v.to_le_bytes());
    }

    pub(crate) fn finish(&self) -> u64 {
        self.0
    }
}

impl Default for Fnv1a {
    fn default() -> Self {
        Self::new()
    }
}

/// A file's length and its XXH3-64 hash, as a sweep's manifest records each file it made from its
/// journal. XXH3 reads at memory speed, so checking a file costs little more than reading it; it is not a
/// defence against a forger, only against a file changed, cut, damaged or replaced by mistake.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct FileSum {
    /// The file's length in bytes.
    pub(crate) bytes: u64,
    /// Its XXH3-64 hash (seed 0), in 16 hex digits.
    pub(crate) xxh3: String,
}

impl FileSum {
    /// The checksum of the file at `path`, read in pieces.
    pub(crate) fn of_file(path: &Path) -> std::io::Result<FileSum> {
        let mut file = std::fs::File::open(path)?;
        let mut sum = Summer::new();
        let mut buf = vec![0u8; 1 << 16];
        loop {
            match file.read(&mut buf) {
                Ok(0) => return Ok(sum.finish()),
                Ok(n) => sum.update(&buf[..n]),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
    }

    /// The checksum of `bytes`.
    pub(crate) fn of_bytes(bytes: &[u8]) -> FileSum {
        let mut sum = Summer::new();
        sum.update(bytes);
        sum.finish()
    }
}

impl std::fmt::Display for FileSum {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} bytes, xxh3 {}", self.bytes, self.xxh3)
    }
}

/// A [`FileSum`] in the making: fed the bytes of a file in order, as they are written. (The hasher's
/// state, half a kilobyte with its buffer, is boxed: a file being written carries one.)
#[derive(Default)]
pub(crate) struct Summer {
    hasher: Box<twox_hash::XxHash3_64>,
    bytes: u64,
}

impl Summer {
    pub(crate) fn new() -> Summer {
        Summer::default()
    }

    pub(crate) fn update(&mut self, bytes: &[u8]) {
        self.hasher.write(bytes);
        self.bytes += bytes.len() as u64;
    }

    pub(crate) fn finish(&self) -> FileSum {
        FileSum {
            bytes: self.bytes,
            xxh3: format!("{:016x}", self.hasher.finish()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_sum_is_xxh3_of_the_bytes_however_they_are_fed() {
        // The published XXH3-64 of the empty input (seed 0).
        assert_eq!(FileSum::of_bytes(b"").xxh3, "2d06800538d394c2");
        let bytes: Vec<u8> = (0..200_000u32).map(|i| (i * 7 % 251) as u8).collect();
        let mut pieces = Summer::new();
        for chunk in bytes.chunks(977) {
            pieces.update(chunk);
        }
        assert_eq!(pieces.finish(), FileSum::of_bytes(&bytes));
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("f"), &bytes).unwrap();
        assert_eq!(
            FileSum::of_file(&dir.path().join("f")).unwrap(),
            FileSum::of_bytes(&bytes)
        );
        assert_eq!(FileSum::of_bytes(&bytes).bytes, 200_000);
    }

    #[test]
    fn fnv1a_known_value() {
        // The published FNV-1a 64 test vector for "a".
        let mut h = Fnv1a::new();
        h.write(b"a");
        assert_eq!(h.finish(), 0xaf63_dc4c_8601_ec8c);
    }
}
