//! Making a written file durable before and after it is renamed into place: its data
//! synced to the disk, then the folder's entry (the rename itself).

use std::fs::File;
use std::path::Path;

/// Syncs the file at `path` (data and metadata) to the disk.
pub fn sync_file(path: &Path) -> std::io::Result<()> {
    File::open(path)?.sync_all()
}

/// Syncs the folder holding `path`, so that a rename into it survives a crash.
pub fn sync_parent(path: &Path) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    File::open(dir)?.sync_all()
}

/// Syncs a folder, so a new file or a rename in it survives a power cut.
pub fn sync_dir(dir: &Path) -> std::io::Result<()> {
    File::open(dir)?.sync_all()
}

/// Writes `bytes` to `path` durably and atomically: a temporary beside it, synced, renamed
/// into place, then the folder synced. A reader sees the old file or the new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let tmp = path.with_extension("tmp");
    let result = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        sync_parent(path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// CRC-32C and length of the file at `path`, read a MB at a time.
pub fn file_crc32c(path: &Path) -> std::io::Result<(u32, u64)> {
    use std::io::Read;
    let mut f = File::open(path)?;
    let mut buf = vec![0u8; 1 << 20];
    let (mut crc, mut len) = (!0u32, 0u64);
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            return Ok((!crc, len));
        }
        crc = lbsweep::record::crc32c_update(crc, &buf[..n]);
        len += n as u64;
    }
}
