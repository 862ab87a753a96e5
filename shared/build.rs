//! Fingerprints the library's source: `LBSWEEP_SOURCE_HASH` is an FNV-1a hash of every
//! file under src/ (paths and contents, in path order). Two builds share it exactly when
//! they compute the same thing, so a worker built from other code is refused and a journal
//! written by other code is recomputed (see src/protocol.rs).

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).expect("read src").map(|e| e.expect("entry").path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    // Read when the script runs, not baked in when it is compiled: a target folder shared
    // by two clones may reuse the compiled script for either.
    let manifest = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let root = Path::new(&manifest);
    let mut all = Vec::new();
    files(&root.join("src"), &mut all);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for b in bytes {
            h ^= *b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for p in &all {
        let rel = p.strip_prefix(root).expect("under the crate").to_string_lossy().replace('\\', "/");
        eat(rel.as_bytes());
        eat(&[0]);
        eat(&std::fs::read(p).expect("read source"));
        eat(&[0]);
    }
    eat(std::env::var("CARGO_PKG_VERSION").unwrap_or_default().as_bytes());
    println!("cargo:rustc-env=LBSWEEP_SOURCE_HASH={h:016x}");
    println!("cargo:rerun-if-changed=src");
}
