//! The one place where lbsweep values become bytes and back (journal records and network
//! messages alike): bincode 2.0.1 with its standard configuration and a decode size
//! limit, so a corrupt or hostile payload is an error, never a huge allocation or a panic.
//!
//! bincode is pinned at 2.0.1 (3.0.0 is a tombstone release, RUSTSEC-2025-0141); keeping
//! every call here lets the codec be swapped (postcard, wincode) without touching callers.

use serde::{Serialize, de::DeserializeOwned};

/// Largest payload decoded (bytes).
pub const MAX_DECODE_BYTES: usize = 256 << 20;

/// A value that could not be encoded or decoded.
#[derive(Debug, thiserror::Error)]
pub enum CodecError {
    #[error("encode: {0}")]
    Encode(String),
    #[error("decode: {0}")]
    Decode(String),
    #[error("decode: {trailing} trailing bytes after the value")]
    Trailing { trailing: usize },
}

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<MAX_DECODE_BYTES>()
}

pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, CodecError> {
    bincode::serde::encode_to_vec(value, config()).map_err(|e| CodecError::Encode(e.to_string()))
}

/// Decodes a whole buffer (trailing bytes are an error: the payload is not what it claims).
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CodecError> {
    let (v, n) = bincode::serde::decode_from_slice(bytes, config()).map_err(|e| CodecError::Decode(e.to_string()))?;
    if n != bytes.len() {
        return Err(CodecError::Trailing { trailing: bytes.len() - n });
    }
    Ok(v)
}

/// Decodes a value from the start of `bytes`, ignoring what follows: the leading field of
/// a larger message (a journal record's task id, read without decoding its runs).
pub fn decode_prefix<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CodecError> {
    bincode::serde::decode_from_slice(bytes, config()).map(|(v, _)| v).map_err(|e| CodecError::Decode(e.to_string()))
}

/// FNV-1a 64-bit hash, hex: a stable fingerprint of bytes (plans, models).
pub fn fingerprint(bytes: &[u8]) -> String {
    let mut h = Fnv::default();
    h.add(bytes);
    h.hex()
}

/// The FNV-1a hash of `value`'s encoding followed by `suffix`, hashed as it is encoded:
/// the same number as hashing the bytes, without holding them (a plan of a million runs
/// encodes to about 100 MB, and a growing buffer briefly needs twice that).
pub fn hash_encoded<T: Serialize>(value: &T, suffix: &[u8]) -> Result<u64, CodecError> {
    let mut h = Fnv::default();
    bincode::serde::encode_into_std_write(value, &mut h, config()).map_err(|e| CodecError::Encode(e.to_string()))?;
    h.add(suffix);
    Ok(h.0)
}

/// FNV-1a 64-bit hash of bytes (not a checksum: records use CRC-32C, see `record`).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = Fnv::default();
    h.add(bytes);
    h.0
}

/// FNV-1a, 64 bit, fed in pieces.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn add(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= *b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

impl std::io::Write for Fnv {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.add(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_corruption() {
        let v: (u64, Vec<f64>, String) = (7, vec![1.5, -2.0], "x".into());
        let b = encode(&v).unwrap();
        assert_eq!(decode::<(u64, Vec<f64>, String)>(&b).unwrap(), v);
        assert!(decode::<(u64, Vec<f64>, String)>(&b[..b.len() - 1]).is_err());
        let mut longer = b.clone();
        longer.push(0);
        assert!(matches!(decode::<(u64, Vec<f64>, String)>(&longer), Err(CodecError::Trailing { .. })));
        // A length prefix claiming an absurd size is refused, not allocated.
        let bogus = [0u8, 0xfd, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x7f];
        assert!(decode::<(u8, Vec<u8>)>(&bogus).is_err());
    }

    #[test]
    fn streamed_fingerprint_equals_the_fingerprint_of_the_bytes() {
        let v: (u64, Vec<f64>, String) = (7, vec![1.5, -2.0], "x".into());
        let whole = [encode(&v).unwrap().as_slice(), b"0.1.0"].concat();
        assert_eq!(format!("{:016x}", hash_encoded(&v, b"0.1.0").unwrap()), fingerprint(&whole));
        assert_eq!(fingerprint(b""), "cbf29ce484222325");
    }
}
