#!/usr/bin/env python3
"""The umbrella headers name every public header, and no public header includes an internal one.

Usage: check_headers.py [ROOT]

include/logpsm/hw.h must include every include/logpsm/hw/*.h, include/logpsm/logpsm.h must
include logpsm/hw.h and every other include/logpsm/<module>/*.h; a header under include/ may
include only "logpsm/..." headers of the project (an installed consumer has nothing else).
Prints one line per problem and exits 1 if there is any.
"""
import os
import re
import sys

INCLUDE = re.compile(r'^#include "([^"]+)"', re.M)


def includes(path):
    with open(path, encoding="utf-8") as f:
        return INCLUDE.findall(f.read())


def main(root):
    base = os.path.join(root, "include")
    problems = []
    public = []
    for folder, _, files in os.walk(os.path.join(base, "logpsm")):
        for name in files:
            if name.endswith(".h"):
                public.append(os.path.relpath(os.path.join(folder, name), base))
    for header in sorted(public):
        for inc in includes(os.path.join(base, header)):
            if not inc.startswith("logpsm/") or not os.path.exists(os.path.join(base, inc)):
                problems.append(f"include/{header}: includes {inc}, which is not a public header")
    umbrella_hw = set(includes(os.path.join(base, "logpsm", "hw.h")))
    umbrella_all = set(includes(os.path.join(base, "logpsm", "logpsm.h")))
    if "logpsm/hw.h" not in umbrella_all:
        problems.append("include/logpsm/logpsm.h: does not include logpsm/hw.h")
    for header in sorted(public):
        if header in ("logpsm/hw.h", "logpsm/logpsm.h"):
            continue
        if header.startswith("logpsm/hw/"):
            if header not in umbrella_hw:
                problems.append(f"include/logpsm/hw.h: does not include {header}")
        elif header not in umbrella_all:
            problems.append(f"include/logpsm/logpsm.h: does not include {header}")
    for p in problems:
        print(p)
    print(f"check_headers: {len(public)} public headers, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "."))
