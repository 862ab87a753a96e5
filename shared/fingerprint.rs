//! The build fingerprint's hash (`LBSWEEP_SOURCE_HASH`, read by
//! `protocol::build_fingerprint`): compiled into the build script (`build.rs`) and into its
//! test (`tests/fingerprint.rs`), so the test checks the very code the build runs. No
//! dependency: a build script has only std.
//!
//! **What it covers.** Every file under `src/` except [`EXCLUDED`], with its path: the
//! model, the integrator, the analysis, the sweeps (planning, task execution), `run.rs`,
//! `math.rs`, `error.rs` (its messages are written into failed runs), and the bytes results
//! are kept and sent as. A file that is not excluded counts, so a new file counts until it
//! is shown to compute nothing. The excluded files are the modules behind the feature
//! `net`: the library builds and computes without them, and `tests/tests/layers.rs` keeps
//! every other module from importing them.
//!
//! `codec.rs`, `record.rs` and `protocol.rs` count although the record layout has its own
//! version number (`FORMAT_VERSION`): that number is bumped by hand, and bincode decodes a
//! body whose fields were reordered or retyped into a value of the new layout without an
//! error. The fingerprint is what refuses a worker whose messages mean something else, and
//! what recomputes a journal whose records were encoded (`codec.rs`), framed (`record.rs`)
//! or stamped with a plan fingerprint (`codec.rs`) another way; `protocol.rs` holds that
//! refusal itself.
//!
//! **How.** A Rust file is hashed as its tokens ([`normalise`]): comments (`//`, `///`,
//! `//!`, `/* */`, nested) are dropped and whitespace is reduced to what keeps tokens
//! apart, so editing or reflowing a comment leaves the hash as it is, while any change of
//! a token (a name, a number, a string literal, an attribute) changes it. Another file is
//! hashed byte for byte. FNV-1a, 64 bit, over (path, 0, normalised content, 0) per file in
//! path order, then the package version.

use std::path::{Path, PathBuf};

/// Files (relative to the crate root) whose content never reaches a result, and why.
pub const EXCLUDED: [(&str, &str); 2] = [
    ("src/cli.rs", "the command-line pieces both binaries share (feature `net`)"),
    ("src/net.rs", "the Zenoh session and its configs (feature `net`): transport only"),
];

/// The fingerprint of the crate at `root` (its `src/` folder) for package version
/// `version`.
pub fn fingerprint(root: &Path, version: &str) -> u64 {
    let mut h = Fnv::new();
    for (rel, path) in covered(root) {
        h.add(rel.as_bytes());
        h.add(&[0]);
        if rel.ends_with(".rs") {
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
            h.add(normalise(&text).as_bytes());
        } else {
            h.add(&std::fs::read(&path).unwrap_or_else(|e| panic!("read {}: {e}", path.display())));
        }
        h.add(&[0]);
    }
    h.add(version.as_bytes());
    h.0
}

/// The files hashed, in path order: path relative to `root` (with `/`), and full path.
pub fn covered(root: &Path) -> Vec<(String, PathBuf)> {
    let mut all = Vec::new();
    files(&root.join("src"), &mut all);
    all.into_iter()
        .map(|p| (p.strip_prefix(root).expect("under the crate").to_string_lossy().replace('\\', "/"), p))
        .filter(|(rel, _)| !EXCLUDED.iter().any(|(x, _)| x == rel))
        .collect()
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let read = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("read {}: {e}", dir.display()));
    let mut entries: Vec<PathBuf> = read.map(|e| e.expect("directory entry").path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// Rust source as its tokens, in order: comments removed; between two tokens the source
/// separated, one space, except next to a bracket, `,` or `;` (which join no other token);
/// literals verbatim. Two sources with the same normal form lex to the same tokens.
pub fn normalise(source: &str) -> String {
    let s: Vec<char> = source.chars().collect();
    let mut out = String::with_capacity(source.len());
    let mut apart = false;
    let mut i = 0;
    while i < s.len() {
        let c = s[i];
        let next = s.get(i + 1).copied();
        if c.is_whitespace() {
            apart = true;
            i += 1;
        } else if c == '/' && next == Some('/') {
            apart = true;
            i = line_comment_end(&s, i);
        } else if c == '/' && next == Some('*') {
            apart = true;
            i = block_comment_end(&s, i);
        } else {
            let end = token_end(&s, i);
            if apart && out.chars().next_back().is_some_and(|p| !joins_nothing(p)) && !joins_nothing(c) {
                out.push(' ');
            }
            apart = false;
            out.extend(&s[i..end]);
            i = end;
        }
    }
    out
}

/// A character no token continues through: a space beside it never keeps tokens apart.
fn joins_nothing(c: char) -> bool {
    matches!(c, '(' | ')' | '[' | ']' | '{' | '}' | ',' | ';')
}

fn is_word(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The end of a `//` comment (of any kind): its line's newline, left to the caller.
fn line_comment_end(s: &[char], from: usize) -> usize {
    (from..s.len()).find(|&j| s[j] == '\n').unwrap_or(s.len())
}

/// The end of a `/* */` comment (of any kind), past its `*/`; Rust's block comments nest.
fn block_comment_end(s: &[char], from: usize) -> usize {
    let (mut depth, mut j) = (0usize, from);
    while j < s.len() {
        match (s[j], s.get(j + 1).copied()) {
            ('/', Some('*')) => {
                depth += 1;
                j += 2;
            }
            ('*', Some('/')) => {
                depth -= 1;
                j += 2;
                if depth == 0 {
                    return j;
                }
            }
            _ => j += 1,
        }
    }
    s.len()
}

/// The end of the piece starting at `i`: a string or character literal (whole, so nothing
/// inside it is read as a comment), a word (a name, a keyword, a number), or one other
/// character. A literal's prefix (`b`, `c`) is a word of its own, written without a space
/// before the literal; a raw string (`r`, `br`, `cr`) is one piece with its prefix.
fn token_end(s: &[char], i: usize) -> usize {
    match s[i] {
        '"' => string_end(s, i + 1),
        '\'' => quote_end(s, i),
        c if is_word(c) => {
            let end = (i..s.len()).find(|&j| !is_word(s[j])).unwrap_or(s.len());
            let word: String = s[i..end].iter().collect();
            if matches!(word.as_str(), "r" | "br" | "cr") { raw_string_end(s, end).unwrap_or(end) } else { end }
        }
        _ => i + 1,
    }
}

/// The end of a string whose opening `"` is just before `from`: past the first `"` that
/// no backslash escapes.
fn string_end(s: &[char], from: usize) -> usize {
    let mut j = from;
    while j < s.len() {
        match s[j] {
            '\\' => j += 2,
            '"' => return j + 1,
            _ => j += 1,
        }
    }
    s.len()
}

/// A raw string's end, if one starts at `from` (just after its `r`): `#`s, `"`, the text,
/// `"` and as many `#`s. None for a raw identifier (`r#type`).
fn raw_string_end(s: &[char], from: usize) -> Option<usize> {
    let hashes = (from..s.len()).take_while(|&j| s[j] == '#').count();
    if s.get(from + hashes) != Some(&'"') {
        return None;
    }
    let mut j = from + hashes + 1;
    while j < s.len() {
        if s[j] == '"' && (1..=hashes).all(|k| s.get(j + k) == Some(&'#')) {
            return Some(j + 1 + hashes);
        }
        j += 1;
    }
    Some(s.len())
}

/// The end of what starts with a `'`: a character literal (`'x'`, `'"'`, `'\''`,
/// `'\u{e9}'`) as a whole, or a lifetime's or label's tick alone (its name is the next
/// word).
fn quote_end(s: &[char], i: usize) -> usize {
    if s.get(i + 1) == Some(&'\\') {
        // The escaped character may itself be a quote: the literal ends at the next one.
        return (i + 3..s.len()).find(|&j| s[j] == '\'').map_or(s.len(), |j| j + 1);
    }
    if s.get(i + 2) == Some(&'\'') { i + 3 } else { i + 1 }
}

/// FNV-1a, 64 bit, fed in pieces.
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    fn add(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= *b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}
