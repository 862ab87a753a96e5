//! File names derived from run labels (`phase_LABEL.png`): an injective escape, so that
//! distinct labels always give distinct files, and the check that refuses, when the sweep
//! file is read, labels no file name can hold.

/// The longest escaped label: with a `phase_`/`alpha_` prefix, a temporary's `.` and
/// `.tmp`, and the `.png`/`.svg` extension, a name stays under the 255 bytes of common
/// file systems.
pub const MAX_STEM_BYTES: usize = 200;

/// The file-name form of `label`: bytes in `[A-Za-z0-9._-]` kept (so `M0.320` stays
/// readable), every other byte, `%` included, written `%XX` (upper-case hex). Injective:
/// `%` only ever starts an escape, so the label is recovered byte for byte.
pub fn escape_label(label: &str) -> String {
    let mut out = String::with_capacity(label.len());
    for b in label.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-') {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Why `label` cannot name files, if it cannot: empty, `.` or `..`, a control character,
/// or an escaped form longer than [`MAX_STEM_BYTES`].
pub fn label_problem(label: &str) -> Option<String> {
    if label.is_empty() {
        return Some("a label must not be empty".into());
    }
    if label == "." || label == ".." {
        return Some(format!("\"{label}\" cannot name a file"));
    }
    if let Some(c) = label.chars().find(|c| c.is_control()) {
        return Some(format!("contains the control character {:?}", c));
    }
    let n = escape_label(label).len();
    (n > MAX_STEM_BYTES).then(|| format!("too long for a file name ({n} bytes escaped, at most {MAX_STEM_BYTES})"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distinct_labels_give_distinct_names() {
        let labels = ["M0.320", "M0.325", "a/b", "a_b", "a%2Fb", "a b", "a%20b", "é", "%C3%A9", "-x", ".x"];
        let names: std::collections::BTreeSet<String> = labels.iter().map(|l| escape_label(l)).collect();
        assert_eq!(names.len(), labels.len(), "{names:?}");
        assert_eq!(escape_label("M0.320"), "M0.320", "dots are kept");
        assert_eq!(escape_label("a/b"), "a%2Fb");
        assert_eq!(escape_label("a%b"), "a%25b");
        assert!(names.iter().all(|n| n.bytes().all(|b| b.is_ascii_alphanumeric() || b"._-%".contains(&b))));
    }

    #[test]
    fn labels_that_cannot_name_files() {
        for bad in ["", ".", "..", "a\nb", "tab\there", &"x".repeat(MAX_STEM_BYTES + 1), &"/".repeat(70)] {
            assert!(label_problem(bad).is_some(), "{bad:?}");
        }
        for good in ["ref", "M0.3245", "a/b", "..x", &"x".repeat(MAX_STEM_BYTES)] {
            assert_eq!(label_problem(good), None, "{good:?}");
        }
    }
}
