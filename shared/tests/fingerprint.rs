//! The build fingerprint, tested with the code the build script runs (`fingerprint.rs`,
//! compiled here as it is there): the normaliser on made-up sources, then the fingerprint of
//! a copy of this crate's `src/` edited one way at a time. A journal is accepted exactly
//! when its fingerprint equals `build_fingerprint()` (`coordinator/src/engine/journal.rs`,
//! the stamp in `coordinator/src/output/folder.rs`), so an edit that keeps the fingerprint
//! keeps every journal written before it valid.

#[path = "../fingerprint.rs"]
mod fingerprint;

use std::path::{Path, PathBuf};

use fingerprint::{EXCLUDED, normalise};

const CODE: &str = r####"
//! A module.
use std::fmt; // a trailing comment

/// Doc of `f`.
/* a block /* nested */ comment */
pub fn f<'a>(x: &'a str, y: u8) -> (f64, char) {
    let s = "a // not a comment /* nor this */";
    let r = r#"raw "quoted" // text"#;
    let b = b"bytes\" // still a string";
    let q = '"'; // a quote character
    let slash = '/'; let esc = '\''; let u = '\u{e9}';
    let r#type = 1; 'outer: loop { break 'outer; }
    (2.5e-3 * y as f64, q)
}
"####;

/// CODE with its comments edited, reflowed, added and removed, its indentation changed.
const CODE_RECOMMENTED: &str = r####"
//! A module, described
//! differently.
use std::fmt;

/** Doc of `f`, rewritten. */
pub fn f<'a>(x: &'a str, /* inline */ y: u8) -> (f64, char) {
        let s = "a // not a comment /* nor this */"; // a new comment
        let r = r#"raw "quoted" // text"#;
    let b = b"bytes\" // still a string";
    let q = '"';
    let slash = '/';    let esc = '\'';   let u = '\u{e9}';
    let r#type = 1; 'outer: loop { break 'outer; } /* done */
    (/* the value */2.5e-3 * y as f64, q) // the result
}
"####;

#[test]
fn comments_and_whitespace_around_them_do_not_count() {
    assert_eq!(normalise(CODE), normalise(CODE_RECOMMENTED));
    let n = normalise(CODE);
    assert!(!n.contains("A module") && !n.contains("Doc of") && !n.contains("nested") && !n.contains("trailing"), "{n}");
    assert!(!n.contains('\n'), "{n}");
}

#[test]
fn literals_are_kept_whole() {
    let n = normalise(CODE);
    for kept in [
        r#""a // not a comment /* nor this */""#,
        r##"r#"raw "quoted" // text"#"##,
        r#"b"bytes\" // still a string""#,
        "'\"'",
        "'/'",
        r"'\''",
        r"'\u{e9}'",
        "r#type",
        "'outer: loop",
        "<'a>(x: &'a str,y: u8)",
    ] {
        assert!(n.contains(kept), "{kept} is not in {n}");
    }
}

#[test]
fn every_token_counts() {
    let base = normalise(CODE);
    for (from, to) in [
        ("2.5e-3", "2.5e-4"),                     // a number
        ("not a comment", "not a Comment"),       // a string literal
        ("// text", "// texts"),                  // `//` inside a raw string
        ("still a string", "still a strinG"),     // inside a byte string after an escaped quote
        ("'\"'", "'\\''"),                        // a character literal
        ("break 'outer", "continue 'outer"),      // a keyword
        ("y as f64", "y as f32"),                 // a name
        ("(x: &'a str, y", "(x: &'a str, mut y"), // a token added
        ("let r#type", "letr#type"),              // tokens run together
    ] {
        assert!(CODE.contains(from), "{from}");
        let edited = CODE.replacen(from, to, 1);
        assert_ne!(normalise(&edited), base, "{from} -> {to}");
    }
}

#[test]
fn a_comment_marker_inside_a_literal_hides_no_code() {
    // Read as a comment, the literal's marker would hide the code after it (the pair would
    // normalise alike); read as a literal, the marker after it is a comment (the pair
    // normalises alike however the code in that comment differs).
    for (a, b, same) in [
        (r#"let s = "x // y"; let t = 1;"#, r#"let s = "x // y"; let t = 2;"#, false),
        (r#"let s = "/* y"; let t = 1; "*/";"#, r#"let s = "/* y"; let t = 2; "*/";"#, false),
        (r##"let s = r#"a"b // c"#; let t = 1;"##, r##"let s = r#"a"b // c"#; let t = 2;"##, false),
        (r#"let s = r"\"; // "; let t = 1;"#, r#"let s = r"\"; // "; let t = 2;"#, true),
        (r#"let c = '"'; // "; let t = 1;"#, r#"let c = '"'; // "; let t = 2;"#, true),
        (r"let c = '\''; // '; let t = 1;", r"let c = '\''; // '; let t = 2;", true),
        (r#"let c = '\"'; // "; let t = 1;"#, r#"let c = '\"'; // "; let t = 2;"#, true),
    ] {
        assert_eq!(normalise(a) == normalise(b), same, "{a}");
    }
}

/// This crate's `src/`, copied into a fresh folder (`name`) and edited by `edit`: the
/// fingerprint of the result.
fn fingerprint_edited(name: &str, edit: impl FnOnce(&Path)) -> u64 {
    let root = std::env::temp_dir().join(format!("lbsweep-fingerprint-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    copy(&crate_root().join("src"), &root.join("src"));
    edit(&root);
    let fp = fingerprint::fingerprint(&root, env!("CARGO_PKG_VERSION"));
    std::fs::remove_dir_all(&root).unwrap();
    fp
}

fn crate_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn copy(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let target = to.join(p.file_name().unwrap());
        if p.is_dir() { copy(&p, &target) } else { std::fs::copy(&p, &target).map(drop).unwrap() }
    }
}

/// Rewrites the file `rel` (under the copy's root) with `f`; `f` must change it.
fn rewrite(root: &Path, rel: &str, f: impl FnOnce(&str) -> String) {
    let p = root.join(rel);
    let before = std::fs::read_to_string(&p).unwrap();
    let after = f(&before);
    assert_ne!(after, before, "the edit of {rel} changes nothing");
    std::fs::write(&p, after).unwrap();
}

/// The text of `text` with its first line starting (after indentation) with `marker`
/// changed by `f` (the rest of the line after the marker).
fn edit_line(text: &str, marker: &str, f: impl FnOnce(&str) -> String) -> String {
    let mut f = Some(f);
    let lines: Vec<String> = text
        .lines()
        .map(|l| match l.trim_start().strip_prefix(marker) {
            Some(rest) if f.is_some() => {
                let indent = &l[..l.len() - l.trim_start().len()];
                format!("{indent}{marker}{}", (f.take().unwrap())(rest))
            }
            _ => l.to_string(),
        })
        .collect();
    assert!(f.is_none(), "no line starts with {marker:?}");
    lines.join("\n") + "\n"
}

fn this_build() -> u64 {
    lbsweep::protocol::build_fingerprint()
}

#[test]
fn the_copy_has_the_fingerprint_of_this_build() {
    // The same code over the same files: the number every journal of this build carries.
    assert_eq!(fingerprint_edited("same", |_| {}), this_build());
    assert_eq!(fingerprint::fingerprint(&crate_root(), env!("CARGO_PKG_VERSION")), this_build());
}

#[test]
fn a_comment_edited_in_the_cli_or_network_code_keeps_the_fingerprint() {
    for rel in ["src/cli.rs", "src/net.rs"] {
        let fp = fingerprint_edited("comment", |root| {
            rewrite(root, rel, |t| edit_line(t, "///", |rest| format!("{rest} (a typo fixed)")));
        });
        assert_eq!(fp, this_build(), "{rel}");
    }
}

#[test]
fn any_edit_of_an_excluded_file_keeps_the_fingerprint() {
    for (rel, _) in EXCLUDED {
        let fp = fingerprint_edited("excluded", |root| {
            rewrite(root, rel, |t| format!("{t}\npub fn added() -> u32 {{ 7 }}\n"));
        });
        assert_eq!(fp, this_build(), "{rel}");
    }
}

#[test]
fn comments_of_the_model_do_not_count() {
    let fp = fingerprint_edited("model-comment", |root| {
        rewrite(root, "src/model/params.rs", |t| {
            let t = edit_line(t, "///", |rest| format!("{rest}, reworded\n/// over two lines"));
            edit_line(&t, "//!", |rest| format!("   {}", rest.trim_start()))
        });
    });
    assert_eq!(fp, this_build());
}

#[test]
fn a_changed_model_constant_changes_the_fingerprint() {
    let fp = fingerprint_edited("model-constant", |root| {
        rewrite(root, "src/model/params.rs", |t| {
            // The first `const NAME: f64 = number;`, given one more digit.
            let line = t.lines().find(|l| l.contains("const ") && l.contains(": f64 = ") && l.ends_with(';')).unwrap();
            let number = line.split(": f64 = ").nth(1).unwrap().trim_end_matches(';');
            assert!(number.replace('_', "").parse::<f64>().is_ok(), "{line}");
            t.replacen(line, &line.replacen(number, &format!("{number}1"), 1), 1)
        });
    });
    assert_ne!(fp, this_build());
}

#[test]
fn code_that_computes_or_frames_results_counts() {
    // A string literal (an error's text, written into failed runs), a file of the
    // integrator removed, a file added to the analysis, and the protocol's code.
    let edits: [(&str, Box<dyn FnOnce(&Path)>); 4] = [
        ("string", Box::new(|r| rewrite(r, "src/error.rs", |t| t.replacen("is not finite", "is not a finite number", 1)))),
        ("removed", Box::new(|r| std::fs::remove_file(r.join("src/ode/stats.rs")).unwrap())),
        ("added", Box::new(|r| std::fs::write(r.join("src/analysis/extra.rs"), "pub fn extra() {}\n").unwrap())),
        ("protocol", Box::new(|r| rewrite(r, "src/protocol.rs", |t| t.replacen("\"lbsweep\"", "\"lbsweep2\"", 1)))),
    ];
    for (name, edit) in edits {
        assert_ne!(fingerprint_edited(name, edit), this_build(), "{name}");
    }
}

#[test]
fn the_excluded_files_are_the_modules_the_library_computes_without() {
    // Each behind the feature `net`, so the library builds and computes without it.
    let lib = normalise(&std::fs::read_to_string(crate_root().join("src/lib.rs")).unwrap());
    for (rel, why) in EXCLUDED {
        assert!(crate_root().join(rel).is_file(), "{rel} ({why}) does not exist");
        let module = rel.strip_prefix("src/").unwrap().strip_suffix(".rs").unwrap();
        assert!(lib.contains(&format!("#[cfg(feature = \"net\")]pub mod {module};")), "{rel} is not a `net` module: {lib}");
    }
    let covered: Vec<String> = fingerprint::covered(&crate_root()).into_iter().map(|(rel, _)| rel).collect();
    assert!(covered.len() > 50 && covered.iter().all(|c| !EXCLUDED.iter().any(|(x, _)| x == c)), "{covered:?}");
    // Each under `src/`, the folder the build script reruns on.
    let build = std::fs::read_to_string(crate_root().join("build.rs")).unwrap();
    assert!(build.contains("cargo:rerun-if-changed=src\")") && covered.iter().all(|c| c.starts_with("src/")));
    for kept in ["src/lib.rs", "src/math.rs", "src/run.rs", "src/protocol.rs", "src/model/params.rs", "src/sweep/task.rs"] {
        assert!(covered.iter().any(|c| c == kept), "{kept} is not covered");
    }
}
