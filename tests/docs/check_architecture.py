#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Checks that every file and symbol docs/architecture.md names exists in the tree.

    /usr/bin/python3 tests/docs/check_architecture.py [REPO_ROOT]

Rules (exit 1 with one line per problem, 0 when everything resolves):
- every `code` span that looks like a path (has a '/' or a file extension, no spaces) and
  every markdown link target must exist (links relative to docs/, code paths to the root);
- in a table with a "file(s)" and a "symbols" column, each symbol of a row must occur as a
  whole word in one of that row's files;
- in a section whose first paragraph names exactly one file (e.g. the data-flow section,
  pipeline.hpp), every identifier of the section's prose must occur in that file;
- every other `code` span that is an identifier (optionally qualified, with a template
  argument list or a call) must occur as a whole word in a source file of the tree
  (include/, training/, models/, examples/, tests/, CMake files).
"""
import os
import re
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                       os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DOC = os.path.join(ROOT, "docs", "architecture.md")

SOURCE_DIRS = ("include", "training", "models", "examples", "tests", "cmake", "bench")
SOURCE_EXT = (".hpp", ".cpp", ".h", ".py", ".sh", ".cmake", ".txt", ".mjs", ".js")

problems = []


def resolve(path):
    """The existing file or folder a named path stands for, or None."""
    p = path.rstrip("/") if path != "/" else path
    full = os.path.join(ROOT, p)
    if os.path.exists(full):
        return full
    return None


def read(path):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return f.read()
    except (IsADirectoryError, FileNotFoundError):
        return ""


_tree_text = None


def tree_text():
    global _tree_text
    if _tree_text is None:
        parts = [read(os.path.join(ROOT, "CMakeLists.txt"))]
        for d in SOURCE_DIRS:
            for base, dirs, files in os.walk(os.path.join(ROOT, d)):
                dirs[:] = [x for x in dirs if x not in ("data", "node_modules", "corpus")]
                for f in files:
                    if f.endswith(SOURCE_EXT):
                        parts.append(read(os.path.join(base, f)))
        _tree_text = "\n".join(parts)
    return _tree_text


def is_path(tok):
    return " " not in tok and ("/" in tok or re.search(r"\.(hpp|cpp|h|py|sh|md|json|cmake|txt|mjs|js|html)$", tok))


IDENT = re.compile(r"^(?:[A-Za-z_]\w*::)*([A-Za-z_]\w*)(?:<[^>]*>)?(?:\(.*\))?$")


def symbol_of(tok):
    m = IDENT.match(tok)
    return m.group(1) if m else None


def has_word(text, word):
    return re.search(r"(?<![\w])" + re.escape(word) + r"(?![\w])", text) is not None


def split_row(line):
    cells = line.strip().strip("|").split("|")
    return [c.strip() for c in cells]


def main():
    if not os.path.isfile(DOC):
        print(f"check_architecture: {DOC} not found")
        return 1
    text = read(DOC)
    lines = text.split("\n")
    checked_paths = checked_symbols = strict_symbols = 0

    # Markdown links.
    for n, line in enumerate(lines, 1):
        for target in re.findall(r"\]\(([^)\s]+)\)", line):
            if re.match(r"^[a-z]+://", target) or target.startswith("#"):
                continue
            t = target.split("#")[0]
            if not os.path.exists(os.path.normpath(os.path.join(ROOT, "docs", t))):
                problems.append(f"docs/architecture.md:{n}: link target {target} does not exist")
            checked_paths += 1

    # Tables with file and symbol columns: symbols must be in the row's files.
    strict_cells = set()
    header = None
    for n, line in enumerate(lines, 1):
        if not line.lstrip().startswith("|"):
            header = None
            continue
        cells = split_row(line)
        if header is None:
            header = [c.lower() for c in cells]
            continue
        if all(re.fullmatch(r":?-+:?", c) for c in cells if c):
            continue
        fcol = next((i for i, h in enumerate(header) if h in ("file", "files")), None)
        scol = next((i for i, h in enumerate(header) if h == "symbols"), None)
        if fcol is None or scol is None or max(fcol, scol) >= len(cells):
            continue
        files = [t for t in re.findall(r"`([^`]+)`", cells[fcol]) if is_path(t)]
        texts = []
        for f in files:
            r = resolve(f)
            if r:
                texts.append(read(r))
        for tok in re.findall(r"`([^`]+)`", cells[scol]):
            sym = symbol_of(tok)
            if not sym:
                problems.append(f"docs/architecture.md:{n}: `{tok}` in the symbols column is not a symbol")
                continue
            strict_cells.add((n, tok))
            strict_symbols += 1
            if not any(has_word(t, sym) for t in texts):
                problems.append(f"docs/architecture.md:{n}: symbol `{tok}` not found in {', '.join(files) or '(no file)'}")

    # Sections scoped to one file: the single file path of the section's first paragraph.
    scope = {}
    current = None
    first_par = []
    state = "none"
    for n, line in enumerate(lines, 1):
        if line.startswith("## "):
            current, first_par, state = n, [], "head"
            continue
        if current is None:
            continue
        if state == "head" and line.strip() and not line.lstrip().startswith("|"):
            state = "par"
        if state == "par":
            if not line.strip():
                state = "done"
                files = [t for t in re.findall(r"`([^`]+)`", " ".join(first_par))
                         if is_path(t) and not t.endswith("/")]
                if len(set(files)) == 1 and resolve(files[0]):
                    scope[current] = (files[0], read(resolve(files[0])))
            else:
                first_par.append(line)
        elif state == "head" and line.lstrip().startswith("|"):
            state = "done"
    section_of = {}
    current = None
    for n, line in enumerate(lines, 1):
        if line.startswith("## "):
            current = n
        section_of[n] = current
    scoped_symbols = 0

    # Every code span.
    for n, line in enumerate(lines, 1):
        for tok in re.findall(r"`([^`]+)`", line):
            if is_path(tok):
                checked_paths += 1
                if not resolve(tok):
                    problems.append(f"docs/architecture.md:{n}: path {tok} does not exist")
                continue
            if (n, tok) in strict_cells:
                continue
            sym = symbol_of(tok)
            if not sym:
                continue  # commands, flags, tag names, signatures in words
            sc = scope.get(section_of.get(n)) if not line.lstrip().startswith("|") else None
            if sc:
                scoped_symbols += 1
                if not has_word(sc[1], sym):
                    problems.append(f"docs/architecture.md:{n}: `{tok}` not found in {sc[0]}, the file this section describes")
                continue
            checked_symbols += 1
            if not has_word(tree_text(), sym):
                problems.append(f"docs/architecture.md:{n}: `{tok}` is not a name found in the tree")

    for p in problems:
        print(p)
    print(f"check_architecture: {checked_paths} paths, {strict_symbols} symbols checked in their files, "
          f"{scoped_symbols} in the file their section describes, "
          f"{checked_symbols} other names checked in the tree: {len(problems)} problem(s)")
    if strict_symbols < 20 or checked_paths < 20 or scoped_symbols < 10:
        print("check_architecture: too few names found: the table format was not recognised")
        return 1
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
