//! Reading a sweep file from disk: a bounded read (a sweep file is a few kB of TOML; a
//! device or a huge file must not exhaust memory before the parser sees it) and a UTF-8
//! check, each failure a [`SpecError`] naming the file.

use std::io::Read;
use std::path::Path;

use super::spec::SpecError;

/// The largest sweep file read (bytes). The longest shipped file is under 2 kB; a list
/// sweep of 10,000 runs written out is about 1 MiB.
pub const MAX_SWEEP_FILE_BYTES: u64 = 4 << 20;

/// Reads the sweep file at `path`: at most [`MAX_SWEEP_FILE_BYTES`], UTF-8.
pub fn read_sweep_file(path: &Path) -> Result<String, SpecError> {
    let file = path.display().to_string();
    let err = |message: String| SpecError { file: file.clone(), line: None, key: String::new(), message };
    let f = std::fs::File::open(path).map_err(|e| err(e.to_string()))?;
    let mut bytes = Vec::new();
    // One byte more than the cap tells "exactly at the cap" from "larger".
    f.take(MAX_SWEEP_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(|e| err(e.to_string()))?;
    if bytes.len() as u64 > MAX_SWEEP_FILE_BYTES {
        return Err(err(format!("larger than {} MiB: not a sweep file", MAX_SWEEP_FILE_BYTES >> 20)));
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|b| **b == b'\n').count() + 1;
        SpecError { line: Some(line), ..err(format!("not UTF-8 text (invalid byte at offset {at})")) }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let p = std::env::temp_dir().join(format!("lbsweep-read-{}-{name}", std::process::id()));
        std::fs::write(&p, bytes).unwrap();
        p
    }

    #[test]
    fn reads_text_and_refuses_huge_or_binary_files() {
        let p = tmp("ok.toml", b"[bifurcation]\nmach_values = [0.31]\n");
        assert!(read_sweep_file(&p).unwrap().starts_with("[bifurcation]"));
        let p = tmp("bin.toml", b"name = \"a\"\n\xff\xfe\n");
        let e = read_sweep_file(&p).unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
        assert!(e.to_string().contains("not UTF-8") && e.to_string().contains("offset 11"), "{e}");
        // An endless device is cut at the cap instead of filling memory.
        let e = read_sweep_file(Path::new("/dev/zero")).unwrap_err();
        assert!(e.to_string().starts_with("/dev/zero: larger than 4 MiB"), "{e}");
        let e = read_sweep_file(Path::new("/nonexistent/x.toml")).unwrap_err();
        assert!(e.to_string().starts_with("/nonexistent/x.toml: "), "{e}");
    }
}
