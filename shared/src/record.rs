//! The one framing of every byte string lbsweep keeps or sends: journal records on disk and
//! messages between the coordinator and its workers. A record is a 32-byte header, then a
//! body encoded by [`crate::codec`]:
//!
//! ```text
//! offset  size  field
//!      0     4  magic        "LBSR"
//!      4     2  version      FORMAT_VERSION (little-endian, as every field)
//!      6     2  kind         what the body is (RecordKind)
//!      8     8  plan         fingerprint of the sweep's plan (0: not bound to a plan yet)
//!     16     8  model        fingerprint of the code that computes (protocol::build_fingerprint)
//!     24     4  length       body bytes
//!     28     4  checksum     CRC-32C of bytes 0..28 and of the body
//!     32     …  body
//! ```
//!
//! Why one framing: a result a remote worker sends is checked exactly as a journal record
//! is read back (checksum, plan, model, length cap), so the coordinator can append the
//! bytes it received to its journal unchanged, and a bit flipped on disk or on the wire is
//! caught by the same code. The checksum covers the header, so a damaged length or plan
//! field is caught too; the magic lets a reader find the next record after damage.

use crate::codec::{self, CodecError, MAX_DECODE_BYTES};

/// The record layout's version; bumped whenever the header or a body type changes.
pub const FORMAT_VERSION: u16 = 1;
pub const MAGIC: [u8; 4] = *b"LBSR";
pub const HEADER_BYTES: usize = 32;
/// Largest body accepted (the codec's decode limit).
pub const MAX_BODY_BYTES: usize = MAX_DECODE_BYTES;

/// What a record's body holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u16)]
pub enum RecordKind {
    /// A finished task's [`crate::sweep::TaskResult`] (journal, and worker → coordinator).
    TaskResult = 1,
    /// Protocol messages ([`crate::protocol`]).
    LeaseRequest = 2,
    LeaseReply = 3,
    Renew = 4,
    RenewReply = 5,
    Failure = 6,
    Ack = 7,
    LibraryRequest = 8,
    Library = 9,
    /// The answer to a message of results: an [`crate::protocol::Ack`] per record.
    Acks = 10,
}

impl RecordKind {
    fn from_u16(v: u16) -> Option<RecordKind> {
        use RecordKind::*;
        [TaskResult, LeaseRequest, LeaseReply, Renew, RenewReply, Failure, Ack, LibraryRequest, Library, Acks]
            .into_iter()
            .find(|k| *k as u16 == v)
    }
}

/// A checked header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    pub kind: RecordKind,
    pub plan: u64,
    pub model: u64,
    pub length: usize,
}

/// Why bytes are not a record.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RecordError {
    #[error("truncated: {have} bytes where the record needs {need}")]
    Truncated { need: usize, have: usize },
    #[error("not an lbsweep record (bad magic)")]
    BadMagic,
    #[error("record format version {found}, this build reads version {FORMAT_VERSION}")]
    Version { found: u16 },
    #[error("unknown record kind {0}")]
    UnknownKind(u16),
    #[error("body of {length} bytes exceeds the {MAX_BODY_BYTES}-byte limit")]
    TooLong { length: usize },
    #[error("checksum mismatch (stored {stored:08x}, computed {computed:08x}): the record is damaged")]
    Checksum { stored: u32, computed: u32 },
    #[error("expected a {expected:?} record, found {found:?}")]
    WrongKind { expected: RecordKind, found: RecordKind },
    #[error("record of plan {found:016x}, expected plan {expected:016x} (another sweep)")]
    Plan { expected: u64, found: u64 },
    #[error("record computed by model {found:016x}, this build is model {expected:016x} (different code)")]
    Model { expected: u64, found: u64 },
    #[error("body: {0}")]
    Body(String),
}

impl From<CodecError> for RecordError {
    fn from(e: CodecError) -> Self {
        RecordError::Body(e.to_string())
    }
}

/// Frames an already encoded body.
pub fn frame(kind: RecordKind, plan: u64, model: u64, body: &[u8]) -> Vec<u8> {
    frame_as_version(FORMAT_VERSION, kind, plan, model, body)
}

/// Frames a body under another format version: what a build of another version would
/// send (for tests of the refusal, and nothing else).
pub fn frame_as_version(version: u16, kind: RecordKind, plan: u64, model: u64, body: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_BYTES + body.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(kind as u16).to_le_bytes());
    out.extend_from_slice(&plan.to_le_bytes());
    out.extend_from_slice(&model.to_le_bytes());
    out.extend_from_slice(&(body.len() as u32).to_le_bytes());
    let crc = crc32c_update(crc32c_update(!0, &out), body);
    out.extend_from_slice(&(!crc).to_le_bytes());
    out.extend_from_slice(body);
    out
}

/// Encodes `value` and frames it; a body over [`MAX_BODY_BYTES`] is an error (no reader
/// would accept it).
pub fn encode<T: serde::Serialize>(kind: RecordKind, plan: u64, model: u64, value: &T) -> Result<Vec<u8>, CodecError> {
    let body = codec::encode(value)?;
    if body.len() > MAX_BODY_BYTES {
        return Err(CodecError::Encode(format!(
            "a record body of {} bytes exceeds the {MAX_BODY_BYTES}-byte limit (split the task: a smaller `chunk` or `block`)",
            body.len()
        )));
    }
    Ok(frame(kind, plan, model, &body))
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}
fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}
fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

/// Reads the record at the start of `bytes`: its checked header, its body and the bytes it
/// occupies. Trailing bytes after it are left to the caller (a journal segment holds many
/// records; a network message must hold exactly one, see [`parse_one`]).
pub fn parse(bytes: &[u8]) -> Result<(Header, &[u8], usize), RecordError> {
    if bytes.len() < HEADER_BYTES {
        if bytes.len() >= 4 && bytes[..4] != MAGIC {
            return Err(RecordError::BadMagic);
        }
        return Err(RecordError::Truncated { need: HEADER_BYTES, have: bytes.len() });
    }
    if bytes[..4] != MAGIC {
        return Err(RecordError::BadMagic);
    }
    let length = u32_at(bytes, 24) as usize;
    if length > MAX_BODY_BYTES {
        return Err(RecordError::TooLong { length });
    }
    let total = HEADER_BYTES + length;
    if bytes.len() < total {
        return Err(RecordError::Truncated { need: total, have: bytes.len() });
    }
    let stored = u32_at(bytes, 28);
    let computed = !crc32c_update(crc32c_update(!0, &bytes[..28]), &bytes[HEADER_BYTES..total]);
    if stored != computed {
        return Err(RecordError::Checksum { stored, computed });
    }
    // Version and kind are read only once the checksum vouches for them: a damaged field is
    // reported as damage, not as a foreign version.
    let version = u16_at(bytes, 4);
    if version != FORMAT_VERSION {
        return Err(RecordError::Version { found: version });
    }
    let raw_kind = u16_at(bytes, 6);
    let kind = RecordKind::from_u16(raw_kind).ok_or(RecordError::UnknownKind(raw_kind))?;
    let header = Header { kind, plan: u64_at(bytes, 8), model: u64_at(bytes, 16), length };
    Ok((header, &bytes[HEADER_BYTES..total], total))
}

/// What a reader expects of a record.
#[derive(Debug, Clone, Copy)]
pub struct Expect {
    pub kind: RecordKind,
    /// The plan it must belong to (None: any plan).
    pub plan: Option<u64>,
    /// The code that must have computed it (None: any; a worker reads a refusal from a
    /// coordinator of other code).
    pub model: Option<u64>,
}

impl Expect {
    /// Checks a parsed header against these expectations.
    pub fn check(&self, h: &Header) -> Result<(), RecordError> {
        if h.kind != self.kind {
            return Err(RecordError::WrongKind { expected: self.kind, found: h.kind });
        }
        if let Some(m) = self.model
            && m != h.model
        {
            return Err(RecordError::Model { expected: m, found: h.model });
        }
        match self.plan {
            Some(p) if p != h.plan => Err(RecordError::Plan { expected: p, found: h.plan }),
            _ => Ok(()),
        }
    }
}

/// Reads a message that must be exactly one record of the expected kind, plan and model,
/// and decodes its body.
pub fn decode_one<T: serde::de::DeserializeOwned>(bytes: &[u8], expect: &Expect) -> Result<(Header, T), RecordError> {
    let (h, body, used) = parse(bytes)?;
    if used != bytes.len() {
        return Err(RecordError::Body(format!("{} trailing bytes after the record", bytes.len() - used)));
    }
    expect.check(&h)?;
    Ok((h, codec::decode(body)?))
}

/// Cuts a message of records laid end to end (a worker's results of one lease group)
/// into the records, each still framed (each is checked again where it is decoded); the
/// first damaged or truncated one fails the whole message, as would a message of none.
pub fn split(bytes: &[u8]) -> Result<Vec<&[u8]>, RecordError> {
    let mut records = Vec::new();
    let mut at = 0;
    while at < bytes.len() || records.is_empty() {
        let (_, _, used) = parse(&bytes[at..])?;
        records.push(&bytes[at..at + used]);
        at += used;
    }
    Ok(records)
}

/// Offset of the next possible record start after `from` (the next magic), for resuming
/// a scan past damage.
pub fn next_magic(bytes: &[u8], from: usize) -> Option<usize> {
    bytes.get(from..)?.windows(4).position(|w| w == MAGIC).map(|i| from + i)
}

/// CRC-32C (Castagnoli), the checksum of iSCSI, ext4 and Parquet's page CRC alternative:
/// better error detection than CRC-32 for short records. Table-driven, no dependency:
/// `CRC32C_TABLES[0]` is the byte-at-a-time table, `CRC32C_TABLES[k]` advances a byte's
/// contribution by k more bytes, so eight bytes are folded in per step ("slicing-by-8").
/// Why: the checksum was the coordinator's largest single cost per result (a fig4-ours
/// result is ≈ 13 kB, checked when it arrives and again when it is decoded).
const CRC32C_TABLES: [[u32; 256]; 8] = {
    let mut t = [[0u32; 256]; 8];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 { (c >> 1) ^ 0x82F6_3B78 } else { c >> 1 };
            k += 1;
        }
        t[0][i] = c;
        i += 1;
    }
    let mut k = 1;
    while k < 8 {
        let mut i = 0;
        while i < 256 {
            let prev = t[k - 1][i];
            t[k][i] = (prev >> 8) ^ t[0][(prev & 0xff) as usize];
            i += 1;
        }
        k += 1;
    }
    t
};

/// Feeds `bytes` to a running CRC-32C (start from `!0`, finish with `!`): [`crc32c`] of
/// data read a piece at a time.
pub fn crc32c_update(mut crc: u32, bytes: &[u8]) -> u32 {
    let t = &CRC32C_TABLES;
    let mut words = bytes.chunks_exact(8);
    for w in &mut words {
        let lo = crc ^ u32::from_le_bytes([w[0], w[1], w[2], w[3]]);
        crc = t[7][(lo & 0xff) as usize]
            ^ t[6][((lo >> 8) & 0xff) as usize]
            ^ t[5][((lo >> 16) & 0xff) as usize]
            ^ t[4][(lo >> 24) as usize]
            ^ t[3][w[4] as usize]
            ^ t[2][w[5] as usize]
            ^ t[1][w[6] as usize]
            ^ t[0][w[7] as usize];
    }
    crc32c_bytewise(crc, words.remainder())
}

/// The byte-at-a-time CRC-32C step (the definition the sliced one must agree with).
fn crc32c_bytewise(mut crc: u32, bytes: &[u8]) -> u32 {
    for b in bytes {
        crc = CRC32C_TABLES[0][((crc ^ *b as u32) & 0xff) as usize] ^ (crc >> 8);
    }
    crc
}

/// CRC-32C of `bytes`.
pub fn crc32c(bytes: &[u8]) -> u32 {
    !crc32c_update(!0, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32c_matches_the_standard_check_value() {
        // RFC 3720 B.4 / the CRC catalogue's check value for "123456789".
        assert_eq!(crc32c(b"123456789"), 0xE306_9283);
        assert_eq!(crc32c(&[0u8; 32]), 0x8A91_36AA);
        // RFC 3720 B.4: 32 bytes of 0xff, and 0, 1, …, 31.
        assert_eq!(crc32c(&[0xffu8; 32]), 0x62A8_AB43);
        assert_eq!(crc32c(&(0u8..32).collect::<Vec<_>>()), 0x46DD_794E);
    }

    #[test]
    fn the_sliced_crc32c_agrees_with_the_bytewise_one_at_every_length_and_split() {
        let data: Vec<u8> = (0..1000u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect();
        for n in [0, 1, 7, 8, 9, 15, 16, 17, 63, 64, 65, 999, 1000] {
            assert_eq!(crc32c_update(!0, &data[..n]), crc32c_bytewise(!0, &data[..n]), "length {n}");
        }
        // Fed in pieces that do not fall on 8-byte words, the running value is the same.
        let (a, b) = data.split_at(333);
        assert_eq!(crc32c_update(crc32c_update(!0, a), b), crc32c_update(!0, &data));
    }

    #[test]
    fn round_trip_and_every_single_byte_flip_is_caught() {
        let v: (u64, Vec<f64>) = (9, vec![1.0, -2.5, 3.25]);
        let bytes = encode(RecordKind::TaskResult, 0xabc, 0xdef, &v).unwrap();
        let expect = Expect { kind: RecordKind::TaskResult, plan: Some(0xabc), model: Some(0xdef) };
        let (h, back): (Header, (u64, Vec<f64>)) = decode_one(&bytes, &expect).unwrap();
        assert_eq!((h.plan, h.model, back), (0xabc, 0xdef, v));
        for i in 0..bytes.len() {
            for bit in [0x01u8, 0x80] {
                let mut bad = bytes.clone();
                bad[i] ^= bit;
                assert!(decode_one::<(u64, Vec<f64>)>(&bad, &expect).is_err(), "flip of bit {bit:#x} at byte {i} accepted");
            }
        }
    }

    #[test]
    fn truncation_foreign_plan_and_model_are_named() {
        let bytes = encode(RecordKind::TaskResult, 1, 2, &7u32).unwrap();
        let e = Expect { kind: RecordKind::TaskResult, plan: Some(1), model: Some(2) };
        for cut in [0, 3, 31, bytes.len() - 1] {
            assert!(matches!(parse(&bytes[..cut]), Err(RecordError::Truncated { .. })), "cut at {cut}");
        }
        let other_plan = Expect { plan: Some(5), ..e };
        assert!(matches!(decode_one::<u32>(&bytes, &other_plan), Err(RecordError::Plan { .. })));
        let other_model = Expect { model: Some(3), ..e };
        assert!(matches!(decode_one::<u32>(&bytes, &other_model), Err(RecordError::Model { .. })));
        assert!(matches!(decode_one::<u32>(b"GET / HTTP/1.1\r\n\r\n garbage garbage", &e), Err(RecordError::BadMagic)));
        let mut two = bytes.clone();
        two.extend_from_slice(&bytes);
        assert!(decode_one::<u32>(&two, &e).is_err(), "two records are not one message");
        assert_eq!(next_magic(&two, 1), Some(bytes.len()));
    }

    #[test]
    fn a_message_of_records_is_split_into_them_and_damage_anywhere_fails_it() {
        let a = encode(RecordKind::TaskResult, 1, 2, &7u32).unwrap();
        let b = encode(RecordKind::TaskResult, 1, 2, &vec![1.5f64; 9]).unwrap();
        let both = [a.clone(), b.clone()].concat();
        assert_eq!(split(&both).unwrap(), vec![&a[..], &b[..]]);
        assert_eq!(split(&a).unwrap(), vec![&a[..]]);
        assert!(split(&[]).is_err(), "a message of no record");
        assert!(matches!(split(&both[..both.len() - 1]), Err(RecordError::Truncated { .. })));
        let mut bad = both.clone();
        bad[a.len() + 40] ^= 1;
        assert!(matches!(split(&bad), Err(RecordError::Checksum { .. })), "the second record damaged");
    }

    #[test]
    fn an_oversize_length_is_refused_before_reading() {
        let mut bytes = frame(RecordKind::TaskResult, 0, 0, &[1, 2, 3]);
        bytes[24..28].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(matches!(parse(&bytes), Err(RecordError::TooLong { .. })));
    }
}
