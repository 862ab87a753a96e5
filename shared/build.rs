//! Fingerprints the code that computes results: `LBSWEEP_SOURCE_HASH` is a hash of the
//! tokens of every file under src/ but the network and command-line modules (what is
//! covered and why: fingerprint.rs). Two builds share it exactly when they compute the same
//! thing, so a worker built from other code is refused and a journal written by other code
//! is recomputed (see src/protocol.rs); a comment edited anywhere, or any edit of an
//! excluded file, leaves it as it is.

#[path = "fingerprint.rs"]
mod fingerprint;

fn main() {
    // Read when the script runs, not baked in when it is compiled: a target folder shared
    // by two clones may reuse the compiled script for either.
    let manifest = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    let hash = fingerprint::fingerprint(std::path::Path::new(&manifest), &version);
    println!("cargo:rustc-env=LBSWEEP_SOURCE_HASH={hash:016x}");
    // The folder: every file hashed, and any file added to it.
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=fingerprint.rs");
}
