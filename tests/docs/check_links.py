#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Checks that every relative link in the repository's markdown files points at a file or
folder that exists (and, for links with a #fragment into a markdown file, at a heading).

    /usr/bin/python3 tests/docs/check_links.py [REPO_ROOT]

Exit 1 with one line per broken link, 0 when all resolve.
"""
import os
import re
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                       os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SKIP_DIRS = {".git", "build", "node_modules", "dist"}
LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)|!\[[^\]]*\]\(([^)\s]+)\)")


def anchors(md_path):
    """GitHub-style heading anchors of a markdown file."""
    out = set()
    in_code = False
    with open(md_path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("```"):
                in_code = not in_code
            if in_code or not line.startswith("#"):
                continue
            title = line.lstrip("#").strip().lower()
            title = re.sub(r"[^\w\- ]", "", title)
            out.add(title.replace(" ", "-"))
    return out


def main():
    problems = []
    links = files = 0
    for base, dirs, names in os.walk(ROOT):
        dirs[:] = [d for d in dirs if d not in SKIP_DIRS and not d.startswith("build")]
        for name in names:
            if not name.endswith(".md"):
                continue
            path = os.path.join(base, name)
            rel = os.path.relpath(path, ROOT)
            files += 1
            in_code = False
            with open(path, encoding="utf-8") as f:
                for n, line in enumerate(f, 1):
                    if line.lstrip().startswith("```"):
                        in_code = not in_code
                        continue
                    if in_code:
                        continue
                    line = re.sub(r"`[^`]*`", "", line)  # code spans are not links
                    for m in LINK.finditer(line):
                        target = m.group(1) or m.group(2)
                        if re.match(r"^[a-z][a-z0-9+.-]*:", target):
                            continue  # http:, https:, mailto:
                        links += 1
                        file_part, _, frag = target.partition("#")
                        dest = path if not file_part else os.path.normpath(os.path.join(base, file_part))
                        if not os.path.exists(dest):
                            problems.append(f"{rel}:{n}: link {target}: {os.path.relpath(dest, ROOT)} does not exist")
                        elif frag and dest.endswith(".md") and frag.lower() not in anchors(dest):
                            problems.append(f"{rel}:{n}: link {target}: no heading #{frag} in {os.path.relpath(dest, ROOT)}")
    for p in problems:
        print(p)
    print(f"check_links: {links} relative links in {files} markdown files: {len(problems)} broken")
    if files == 0:
        return 1
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
