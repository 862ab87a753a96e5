//! Where an item of a sweep file is in its text, from the spans the `toml` parser records
//! (a header `[table]` or `[[table]]` spans its header line, a key its name, a value its
//! text). Errors use it both ways: a checked key path gives its line
//! ([`Locator::line`]), and a parser error's byte offset gives the key it falls in
//! ([`Locator::key_at`]), with the index of an array-of-tables entry (`runs[1].mach`).

use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// The parsed document of one sweep file (recovered as far as the parser can when the
/// text has syntax errors), for locating items.
pub struct Locator<'a> {
    text: &'a str,
    root: Spanned<DeValue<'a>>,
}

/// One step of a key path.
#[derive(Debug, Clone, Copy)]
enum Step<'p> {
    Key(&'p str),
    Index(usize),
}

/// An item of the document: its dotted path and the bytes it spans.
struct Item {
    path: String,
    span: Range<usize>,
}

impl<'a> Locator<'a> {
    pub fn new(text: &'a str) -> Self {
        let (doc, _) = DeTable::parse_recoverable(text);
        let span = doc.span();
        Locator { text, root: Spanned::new(span, DeValue::Table(doc.into_inner())) }
    }

    /// The 1-based line holding byte `at`.
    pub fn line_of(&self, at: usize) -> usize {
        self.text[..at.min(self.text.len())].matches('\n').count() + 1
    }

    /// The line of the item at `path`, `index` being the entry of the array of tables
    /// named by `path[0]` (`[[runs]]`). Where the item is absent (a missing key, a
    /// default), the line of the deepest enclosing item that is present: the header of its
    /// table. None if not even the first step is in the file.
    pub fn line(&self, path: &[&str], index: Option<usize>) -> Option<usize> {
        let mut steps: Vec<Step> = Vec::with_capacity(path.len() + 1);
        for (n, k) in path.iter().enumerate() {
            steps.push(Step::Key(k));
            if n == 0
                && let Some(i) = index
            {
                steps.push(Step::Index(i));
            }
        }
        let mut value = &self.root;
        let mut found = None;
        for step in steps {
            let next = match (step, value.get_ref()) {
                (Step::Key(k), DeValue::Table(t)) => {
                    t.iter().find(|(key, _)| key.get_ref() == k).map(|(key, v)| (key.span().start, v))
                }
                (Step::Index(i), DeValue::Array(a)) => a.get(i).map(|e| (e.span().start, e)),
                _ => None,
            };
            let Some((start, v)) = next else { break };
            found = Some(start);
            value = v;
        }
        found.map(|b| self.line_of(b))
    }

    /// The dotted key (with array indices) of the smallest item spanning byte `at`: the
    /// key or value a parser error points into, or the header of the table it concerns (a
    /// missing field is reported at its table's header). Empty when `at` is in no item.
    pub fn key_at(&self, at: usize) -> String {
        if let Some(header) = self.header_at(at) {
            return header;
        }
        let mut items = Vec::new();
        collect(&self.root, String::new(), &mut items);
        // Strictly inside first, then at an item's end (an unclosed value); then the smallest,
        // and of equal spans the deepest (an array-of-tables entry over the array).
        items
            .into_iter()
            .filter(|it| it.span.start <= at && at <= it.span.end)
            .min_by_key(|it| (at == it.span.end && it.span.start != it.span.end, it.span.len(), std::cmp::Reverse(it.path.len())))
            .map(|it| it.path)
            .unwrap_or_default()
    }

    /// A syntax error on a table header line (`[bifurcation` unclosed) concerns that
    /// table, whose name the recovered document may not hold: read it from the line.
    fn header_at(&self, at: usize) -> Option<String> {
        let at = at.min(self.text.len());
        let start = self.text[..at].rfind('\n').map_or(0, |i| i + 1);
        let end = self.text[start..].find('\n').map_or(self.text.len(), |i| start + i);
        let line = self.text[start..end].trim();
        let name = line.strip_prefix('[')?.trim_start_matches('[');
        let name = name.split(']').next().unwrap_or(name).trim();
        // Only when the header itself is broken: a well-formed one is in the document.
        let well_formed = line.split('#').next().unwrap_or(line).trim_end().ends_with(']');
        (!well_formed && !name.is_empty()).then(|| name.to_string())
    }
}

/// Every key, value and array entry under `v`, with its path.
fn collect(v: &Spanned<DeValue>, path: String, out: &mut Vec<Item>) {
    match v.get_ref() {
        DeValue::Table(t) => {
            for (k, child) in t.iter() {
                let p = if path.is_empty() { k.get_ref().to_string() } else { format!("{path}.{}", k.get_ref()) };
                out.push(Item { path: p.clone(), span: k.span() });
                out.push(Item { path: p.clone(), span: child.span() });
                collect(child, p, out);
            }
        }
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.push(Item { path: p.clone(), span: e.span() });
                collect(e, p, out);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "[run]\nrecord = 3.0\n[[runs]]\nlabel = \"a\"\n[[runs]]\nmach = 0.3\n\
                        [bifurcation]\nmach = { from = 0.31, to = 0.32, points = 3 }\n";

    #[test]
    fn lines_of_key_paths() {
        let l = Locator::new(TEXT);
        assert_eq!(l.line(&["run", "record"], None), Some(2));
        assert_eq!(l.line(&["runs", "mach"], Some(1)), Some(6));
        assert_eq!(l.line(&["runs", "mach"], Some(0)), Some(3), "missing: the entry's header");
        assert_eq!(l.line(&["bifurcation", "mach", "to"], None), Some(8));
        assert_eq!(l.line(&["model", "mu"], None), None);
    }

    #[test]
    fn keys_at_bytes() {
        let l = Locator::new(TEXT);
        let at = |s: &str| TEXT.find(s).unwrap();
        assert_eq!(l.key_at(at("3.0")), "run.record");
        assert_eq!(l.key_at(at("0.3\n")), "runs[1].mach");
        assert_eq!(l.key_at(at("[[runs]]\nmach")), "runs[1]");
        assert_eq!(l.key_at(at("0.32")), "bifurcation.mach.to");
        let broken = "[run]\nrecord = 3.0\n[bifurcation\nmach_values = [0.31]\n";
        assert_eq!(Locator::new(broken).key_at(broken.find("\nmach_v").unwrap()), "bifurcation");
    }
}
