#!/usr/bin/env bash
# The repository must stand alone: a clone with no folder beside it contains everything
# its code and docs cite. Fails (exit 1, listing file:line) if a file of the repository
#   - refers to the reference folder beside the clone (dot-dot, then "shared"), or to a
#     path under /work/;
#   - cites MODEL.md, DESIGN.md or STYLE.md other than as docs/… (the specification lives
#     in docs/; see docs/conventions.md, "Citations");
#   - holds a ../ path (in Markdown text, or in a comment of a code or config file) that
#     leaves the repository when resolved from the file's folder;
#   - cites a docs/NAME.md that does not exist, or has a relative Markdown link to a file
#     that does not exist.
# Files: those git tracks plus new files not yet added (not ignored), so a document about
# to be committed is checked too. This script is not checked against itself (it names the
# patterns it looks for).
set -euo pipefail
cd "$(dirname "$0")/.."

git ls-files -z --cached --others --exclude-standard | python3 -c '
import os, re, sys

SELF = ".ci/check_standalone.sh"
root = os.getcwd()
files = sorted({f for f in sys.stdin.read().split("\0") if f and f != SELF and os.path.isfile(f)})

OUTSIDE = [
    # (The pattern is spelled in pieces so that this file does not match itself.)
    (re.compile(r"\.\./" + "sha" + "red"), "refers to the reference folder beside the clone (outside the repository)"),
    (re.compile(r"/work/"), "refers to a path under /work/ (outside the repository)"),
    (re.compile(r"(?<!docs/)\b(?:MODEL|DESIGN|STYLE)\.md"), "cites a document outside the repository (use docs/model.md, docs/architecture.md, docs/zenoh.md, docs/conventions.md)"),
]
UP_PATH = re.compile(r"(?:\.\./)+[^\s`\x27\")\]>,;:]*")
DOCS_REF = re.compile(r"(?<![\w/.-])docs/((?:[\w.-]+/)*[\w.-]+\.md)")
MD_LINK = re.compile(r"\]\(([^)\s#]+)(?:#[^)]*)?\)")
HASH_COMMENT = {".toml", ".sh", ".py", ".yml", ".yaml", ".json5", ".cfg", ".ini"}
HASH_COMMENT_NAMES = {"run", ".gitignore", "Dockerfile", "Makefile"}


def comment_part(path, line):
    """The part of a line in which a ../ path is a reference to check: the whole line of
    Markdown and text files, the comment of code and config files, nothing otherwise."""
    ext = os.path.splitext(path)[1]
    name = os.path.basename(path)
    if ext in (".md", ".txt"):
        return line
    if ext == ".rs":
        i = line.find("//")
        return line[i:] if i >= 0 else ""
    if ext in HASH_COMMENT or name in HASH_COMMENT_NAMES:
        i = line.find("#")
        return line[i:] if i >= 0 else ""
    return ""


def leaves_repo(folder, rel):
    target = os.path.normpath(os.path.join(folder, rel))
    return target == ".." or target.startswith("../")


problems = []
for path in files:
    with open(path, "rb") as fh:
        data = fh.read()
    if b"\0" in data:
        continue  # binary (the bundled font)
    text = data.decode("utf-8", errors="replace")
    folder = os.path.dirname(path)
    for n, line in enumerate(text.splitlines(), 1):
        for pattern, why in OUTSIDE:
            if pattern.search(line):
                problems.append(f"{path}:{n}: {why}: {line.strip()}")
        for m in UP_PATH.finditer(comment_part(path, line)):
            if leaves_repo(folder, m.group(0)):
                problems.append(f"{path}:{n}: relative path {m.group(0)} leaves the repository: {line.strip()}")
        for m in DOCS_REF.finditer(line):
            if not os.path.isfile(os.path.join("docs", m.group(1))):
                problems.append(f"{path}:{n}: cites docs/{m.group(1)}, which does not exist")
        if path.endswith(".md"):
            for m in MD_LINK.finditer(line):
                target = m.group(1)
                if re.match(r"^[a-z][a-z0-9+.-]*:", target):
                    continue  # a URL
                if leaves_repo(folder, target):
                    problems.append(f"{path}:{n}: link {target} leaves the repository")
                elif not os.path.exists(os.path.normpath(os.path.join(folder, target))):
                    problems.append(f"{path}:{n}: link {target} points to a file that does not exist")

if problems:
    print("check_standalone: the repository refers to files it does not contain:")
    for p in problems:
        print("  " + p)
    sys.exit(1)
print(f"check_standalone: {len(files)} files checked; every reference stays inside the repository")
'
