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
