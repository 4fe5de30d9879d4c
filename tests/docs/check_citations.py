#!/usr/bin/env python3
"""Every file of the repository that a comment or a document cites exists.

Usage: check_citations.py [ROOT]   (ROOT: the source tree, default the current folder)

Scanned: the tracked files (`git ls-files`; without git, every file under ROOT except build*/
and .git/) whose name ends in .h, .cpp, .inc, .md, .sh, .py, .txt, .cmake or .json, and .ci/run.
Data under fuzz/corpus/ is not scanned (it is input, not prose), nor is this script, whose
text is made of examples.

A citation is checked when it is one of:
  1. A path from the repository's root: a word that starts with one of the top-level folders
     docs/ lib/ hwmodel/ include/ apps/ tests/ data/ scripts/ fuzz/ examples/ python/ cmake/
     .ci/ (not preceded by a letter,
     digit, '.', '/' or '-', so tests/render/x.cpp is not also read as render/x.cpp), made of
     letters, digits and _ . / - characters. Trailing '.', ',', ':' and ';' are dropped.
     The file or folder must exist.
  2. A path relative to a module, as comments write them: a word that starts with one of the
     module folders (core/ scene/ param/ render/ truth/ io/ plot/ analysis/ sweep/ hw/) and
     ends in .h, .cpp or .inc: lib/<path> (sources, internal headers) or include/logpsm/<path>
     (public headers) must exist. An include path logpsm/<path>.h must be include/logpsm/<path>.h.
  3. The name of the original design document outside the repository, written as a bare file
     name (`DESIGN` followed by `.md`, any case of the extension aside): the project cites
     docs/design.md, never that file. Every occurrence fails.
  4. A numbered section of docs/design.md ("docs/design.md sec. 5", "sections 2 and 7"): a
     heading "## 5. ..." must exist there.
  5. A named section of a document: docs/NAME.md followed by ', "Title"' or ' ("Title"': some
     heading of that document must contain Title (case-insensitive). Comment markers at line
     starts are ignored here, so a title may wrap onto the next comment line.

Not checked, by rule: anything containing a glob or placeholder character (* < > { } or three
dots), such as tests/<module>/*_test.cpp or data/views/*.json; paths that start elsewhere, such
as build/..., out/..., DIR/report.json or a bare file name like exp_unit.h (relative to the
citing file's folder); and build products that sit at their source folder's path inside a build
tree, listed in BUILT (apps/logpsm, the executable). A comment naming anything else generated at
run time must write it so that it does not start with the folders above.

Prints one line per broken citation (file:line: what) and exits 1 if there is any.
"""
import os
import re
import subprocess
import sys

TOP = ("docs", "lib", "hwmodel", "include", "apps", "tests", "data", "scripts", "fuzz",
       "examples", "python", "cmake", r"\.ci")
MODULES = ("core", "scene", "param", "render", "truth", "io", "plot", "analysis", "sweep", "hw",
           "logpsm")
EXTENSIONS = (".h", ".cpp", ".inc", ".md", ".sh", ".py", ".txt", ".cmake", ".json")
EXTRA_FILES = (".ci/run",)
NOT_SCANNED = ("fuzz/corpus/", "tests/docs/check_citations.py")
BUILT = ("apps/logpsm",)

WORD = r"[A-Za-z0-9_./\-*<>{}]+"
BEFORE = r"(?<![A-Za-z0-9_./\-])"
TOP_PATH = re.compile(BEFORE + r"((?:" + "|".join(TOP) + r")/" + WORD + ")")
LIB_PATH = re.compile(BEFORE + r"((?:" + "|".join(MODULES) + r")/" + WORD + ")")
OLD_DESIGN = re.compile(r"(?<![A-Za-z0-9_/])" + "DESIGN" + r"\.md", re.IGNORECASE)
DESIGN_SECTIONS = re.compile(
    r"docs/design\.md,?\s+(?:sec\.|secs\.|section|sections)\s+(\d+(?:(?:\s*,\s*|\s+and\s+)\d+)*)")
NAMED_SECTION = re.compile(r'(docs/[A-Za-z0-9_\-]+\.md)(?:,\s*|\s+\()"([^"]+)"')
PLACEHOLDER = re.compile(r"[*<>{}]|\.\.\.")


def tracked_files(root):
    try:
        out = subprocess.run(["git", "-C", root, "ls-files"], check=True, capture_output=True,
                             text=True).stdout
        names = out.splitlines()
    except (OSError, subprocess.CalledProcessError):
        names = []
        for folder, dirs, files in os.walk(root):
            rel = os.path.relpath(folder, root)
            dirs[:] = [d for d in dirs
                       if not (rel == "." and (d.startswith("build") or d == ".git"))]
            for f in files:
                names.append(os.path.normpath(os.path.join(rel, f)))
    return sorted(n for n in names
                  if (n.endswith(EXTENSIONS) or n in EXTRA_FILES)
                  and not n.startswith(NOT_SCANNED))


def headings(root, doc):
    try:
        with open(os.path.join(root, doc), encoding="utf-8") as f:
            return [line.lstrip("#").strip() for line in f if line.startswith("#")]
    except OSError:
        return None


def clean(path):
    return path.rstrip(".,:;")


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "."
    files = tracked_files(root)
    problems = []
    design_numbers = set()
    for h in headings(root, "docs/design.md") or []:
        m = re.match(r"(\d+)\.", h)
        if m:
            design_numbers.add(m.group(1))
    for name in files:
        try:
            with open(os.path.join(root, name), encoding="utf-8") as f:
                text = f.read()
        except (OSError, UnicodeDecodeError):
            continue
        lines = text.split("\n")
        for number, line in enumerate(lines, 1):
            where = f"{name}:{number}"
            for m in TOP_PATH.finditer(line):
                path = clean(m.group(1))
                if PLACEHOLDER.search(path) or path in BUILT:
                    continue
                if not os.path.exists(os.path.join(root, path)):
                    problems.append(f"{where}: cites {path}, which does not exist")
            for m in LIB_PATH.finditer(line):
                path = clean(m.group(1))
                if PLACEHOLDER.search(path) or not path.endswith((".h", ".cpp", ".inc")):
                    continue
                # A module's internal header or source sits under lib/, its public header
                # under include/logpsm/; logpsm/... is an include path from include/.
                candidates = [os.path.join(root, "include", path)] if path.startswith(
                    "logpsm/") else [os.path.join(root, "lib", path),
                                     os.path.join(root, "include", "logpsm", path)]
                if not any(os.path.exists(c) for c in candidates):
                    problems.append(f"{where}: cites {path}, which is neither "
                                    f"lib/{path} nor include/logpsm/{path}")
            for m in OLD_DESIGN.finditer(line):
                problems.append(f"{where}: cites {m.group(0)}, which is not in the "
                                "repository (cite docs/design.md)")
        # Section references may wrap: join lines, dropping comment markers at line starts.
        joined = re.sub(r"\n[ \t]*(?://+|#+)?[ \t]*", " ", text)
        for m in DESIGN_SECTIONS.finditer(joined):
            for n in re.findall(r"\d+", m.group(1)):
                if n not in design_numbers:
                    problems.append(f"{name}: cites docs/design.md section {n}, "
                                    "which does not exist")
        for m in NAMED_SECTION.finditer(joined):
            doc, title = m.group(1), m.group(2)
            found = headings(root, doc)
            if found is None:
                continue  # reported above as a missing file
            if not any(title.lower() in h.lower() for h in found):
                problems.append(f'{name}: cites {doc}, "{title}", which has no such heading')
    for p in problems:
        print(p)
    print(f"check_citations: {len(files)} files scanned, {len(problems)} broken citations")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
