#!/usr/bin/env python3
"""The layer test (ctest layers_check): checks includes and link lines against the layer table.

    check_layers.py <repository root>      check the tree; exit 0 if it keeps the table, else 1
    check_layers.py --self-test            check the checker on small trees with known faults

The one source is the table under "## Layers" in docs/architecture.md, with the columns
layer | folder | target | may include. For every row:
  - the table itself: every layer named under "may include" is a layer of an earlier row (lower
    in the table), so nothing may include upward and there is no cycle;
  - every `#include "<folder>/..."` in <folder>/*.h and <folder>/*.cpp (its test/ folder is not
    checked: tests may use any layer) names its own folder or the folder of a layer it may
    include; a quoted include of another folder that is no layer is an error too;
  - for a folder in lib/: its CMakeLists.txt defines the row's target as an ALIAS, and the
    target_link_libraries of the aliased target link only ridesense:: targets of layers it may
    include (external libraries are not checked); in apps/ every target_link_libraries line.
And every folder of lib/ has a row. Each violation is printed as one line naming the file and
line; the exit status is 1 if there is any, 2 for a usage error or an unreadable table.
Python 3 standard library only.
"""

import os
import re
import sys
import tempfile

DOC = os.path.join("docs", "architecture.md")
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
ALIAS = re.compile(r"add_library\(\s*(ridesense::\w+)\s+ALIAS\s+(\w+)\s*\)")
LINKED_TARGET = re.compile(r"ridesense::(\w+)")


class TableError(Exception):
    """The layer table cannot be read."""


class Layer:
    def __init__(self, name, folder, target, may_include, line):
        self.name = name
        self.folder = folder          # relative to the root, e.g. "lib/math" or "apps"
        self.target = target          # "ridesense::math", or None (apps)
        self.may_include = may_include
        self.line = line              # of its row in the doc

    @property
    def prefix(self):
        """What an include of this layer starts with: "math" for lib/math."""
        return os.path.basename(self.folder)


def cell_text(cell):
    return cell.strip().replace("`", "").strip()


def read_table(root):
    """The rows of the layer table, lowest first. Raises TableError."""
    path = os.path.join(root, DOC)
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().split("\n")
    except OSError as e:
        raise TableError(f"{DOC}: cannot read: {e.strerror}")
    try:
        start = next(i for i, l in enumerate(lines) if l.strip() == "## Layers")
    except StopIteration:
        raise TableError(f'{DOC}: no section "## Layers"')
    header, layers = None, []
    for i in range(start + 1, len(lines)):
        line = lines[i].strip()
        if line.startswith("## "):
            break
        if not line.startswith("|"):
            if header is not None and layers:
                break  # the table ended
            continue
        cells = [cell_text(c) for c in line.strip("|").split("|")]
        if header is None:
            header = [c.lower() for c in cells]
            missing = [c for c in ("layer", "folder", "target", "may include") if c not in header]
            if missing:
                raise TableError(f"{DOC}:{i + 1}: the layer table has no column {', '.join(missing)}")
            continue
        if all(set(c) <= set("-: ") for c in cells):
            continue  # the separator row
        if len(cells) != len(header):
            raise TableError(f"{DOC}:{i + 1}: {len(cells)} cells, expected {len(header)}")
        row = dict(zip(header, cells))
        target = row["target"] if row["target"].startswith("ridesense::") else None
        allowed = row["may include"]
        may_include = [] if allowed in ("", "—", "-") else [a.strip() for a in allowed.split(",")]
        layers.append(Layer(row["layer"], row["folder"].rstrip("/"), target, may_include, i + 1))
    if not layers:
        raise TableError(f'{DOC}: no layer table under "## Layers"')
    return layers


def check_table(layers):
    problems, seen = [], set()
    for layer in layers:
        if layer.name in seen:
            problems.append(f"{DOC}:{layer.line}: layer {layer.name} has two rows")
        for other in layer.may_include:
            if other not in seen:
                where = "is not a layer" if other not in {l.name for l in layers} else \
                    "is not below it in the table"
                problems.append(f"{DOC}:{layer.line}: layer {layer.name} may include {other}, "
                                f"which {where}")
        seen.add(layer.name)
    return problems


def allowed_text(layer):
    return ", ".join(layer.may_include) if layer.may_include else "nothing below it"


def check_includes(root, layers, counts):
    problems = []
    by_prefix = {l.prefix: l for l in layers}
    for layer in layers:
        folder = os.path.join(root, layer.folder)
        if not os.path.isdir(folder):
            problems.append(f"{DOC}:{layer.line}: folder {layer.folder} of layer {layer.name} "
                            "does not exist")
            continue
        for name in sorted(os.listdir(folder)):
            if not name.endswith((".h", ".cpp")):
                continue
            rel = os.path.join(layer.folder, name)
            with open(os.path.join(folder, name), encoding="utf-8", errors="replace") as f:
                for number, text in enumerate(f, start=1):
                    m = INCLUDE.match(text)
                    if not m or "/" not in m.group(1):
                        continue
                    counts["includes"] += 1
                    prefix = m.group(1).split("/", 1)[0]
                    if prefix == layer.prefix:
                        continue
                    target = by_prefix.get(prefix)
                    if target is None:
                        problems.append(f'{rel}:{number}: includes "{m.group(1)}": {prefix}/ is '
                                        f"no layer of the table in {DOC}")
                    elif target.name not in layer.may_include:
                        problems.append(f'{rel}:{number}: includes "{m.group(1)}": layer '
                                        f"{layer.name} may include {allowed_text(layer)} "
                                        f"({DOC}, Layers), not {target.name}")
            counts["files"] += 1
    return problems


def link_commands(text):
    """(line, first argument, body) of every target_link_libraries(...) call of a CMake file."""
    text_no_comments = re.sub(r"#[^\n]*", "", text)
    for m in re.finditer(r"target_link_libraries\s*\(", text_no_comments):
        depth, end = 1, m.end()
        while end < len(text_no_comments) and depth:
            depth += {"(": 1, ")": -1}.get(text_no_comments[end], 0)
            end += 1
        body = text_no_comments[m.end():end - 1]
        words = body.split()
        line = text_no_comments.count("\n", 0, m.start()) + 1
        yield line, (words[0] if words else ""), body


def check_links(root, layers, counts):
    problems = []
    by_target = {l.target: l for l in layers if l.target}
    for layer in layers:
        cmake = os.path.join(layer.folder, "CMakeLists.txt")
        try:
            with open(os.path.join(root, cmake), encoding="utf-8") as f:
                text = f.read()
        except OSError:
            if layer.target:
                problems.append(f"{cmake}: missing (layer {layer.name}, target {layer.target})")
            continue
        own = None
        if layer.target:
            aliases = {a: real for a, real in ALIAS.findall(text)}
            own = aliases.get(layer.target)
            if own is None:
                problems.append(f"{cmake}: no add_library({layer.target} ALIAS ...), the target "
                                f"of layer {layer.name} in {DOC}")
                continue
        for line, first, body in link_commands(text):
            if own is not None and first != own:
                continue  # a test's links, not the library's
            counts["link lines"] += 1
            for name in LINKED_TARGET.findall(body):
                target = by_target.get("ridesense::" + name)
                if target is None:
                    problems.append(f"{cmake}:{line}: links ridesense::{name}, which is the "
                                    f"target of no layer in {DOC}")
                elif target is not layer and target.name not in layer.may_include:
                    problems.append(f"{cmake}:{line}: links ridesense::{name}: layer "
                                    f"{layer.name} may link {allowed_text(layer)} ({DOC}, "
                                    f"Layers), not {target.name}")
    return problems


def check_lib_folders(root, layers):
    known = {os.path.normpath(l.folder) for l in layers}
    lib = os.path.join(root, "lib")
    if not os.path.isdir(lib):
        return []
    return [f"lib/{name}: a folder of lib/ without a row in the layer table of {DOC}"
            for name in sorted(os.listdir(lib))
            if os.path.isdir(os.path.join(lib, name)) and os.path.join("lib", name) not in known]


def check_tree(root):
    """(problems, counts); raises TableError."""
    layers = read_table(root)
    counts = {"files": 0, "includes": 0, "link lines": 0, "layers": len(layers)}
    problems = check_table(layers)
    problems += check_lib_folders(root, layers)
    problems += check_includes(root, layers, counts)
    problems += check_links(root, layers, counts)
    return problems, counts


# --- self-test ------------------------------------------------------------------------------

SELF_TEST_DOC = """# Architecture

## Layers

| layer | folder | target | may include |
|---|---|---|---|
| math | `lib/math` | `ridesense::math` | — |
| vehicle | `lib/vehicle` | `ridesense::vehicle` | math |
| pipeline | `lib/pipeline` | `ridesense::pipeline` | math, vehicle |
| apps | `apps` | one executable per tool | math, vehicle, pipeline |

## Next section
"""


def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def library_cmake(name, links):
    return (f"add_library(ridesense_{name} x.cpp)\n"
            f"add_library(ridesense::{name} ALIAS ridesense_{name})\n"
            f"target_link_libraries(ridesense_{name}\n  PUBLIC {links} PRIVATE Threads::Threads)\n"
            f"ridesense_add_tests_in(. LIBS ridesense::{name} ridesense::pipeline)\n")


def good_tree(root):
    write(root, DOC, SELF_TEST_DOC)
    write(root, "lib/math/types.h", '#pragma once\n#include <vector>\n#include "math/other.h"\n')
    write(root, "lib/math/CMakeLists.txt", library_cmake("math", "Eigen3::Eigen"))
    write(root, "lib/math/test/types_test.cpp", '#include "pipeline/run.h"\n')  # tests: free
    write(root, "lib/vehicle/parameters.h", '#include "math/types.h"\n')
    write(root, "lib/vehicle/CMakeLists.txt", library_cmake("vehicle", "ridesense::math"))
    write(root, "lib/pipeline/run.cpp", '#include "pipeline/run.h"\n# include "vehicle/parameters.h"\n')
    write(root, "lib/pipeline/CMakeLists.txt",
          library_cmake("pipeline", "ridesense::vehicle ridesense::math"))
    write(root, "apps/main.cpp", '#include "cli_common.h"\n#include "pipeline/run.h"\n')
    write(root, "apps/CMakeLists.txt", "add_executable(tool main.cpp)\n"
          "target_link_libraries(tool PRIVATE ridesense::pipeline CLI11::CLI11)\n")


def self_test():
    """Each case: a fault put into a tree that passes, and the one line expected for it."""
    cases = [
        ("nothing wrong", None, None),
        ("a lower layer includes a higher one", "lib/math/bad.h", '#include "pipeline/run.h"\n',
         'lib/math/bad.h:1: includes "pipeline/run.h": layer math may include nothing below it'),
        ("a layer includes one not in its list", "lib/vehicle/bad.cpp",
         '\n#include "apps/x.h"\n', 'lib/vehicle/bad.cpp:2: includes "apps/x.h": layer vehicle'),
        ("an include of a folder that is no layer", "apps/other.cpp", '#include "foo/bar.h"\n',
         'apps/other.cpp:1: includes "foo/bar.h": foo/ is no layer'),
        ("a library links a higher layer", "lib/vehicle/CMakeLists.txt",
         library_cmake("vehicle", "ridesense::math ridesense::pipeline"),
         "lib/vehicle/CMakeLists.txt:3: links ridesense::pipeline: layer vehicle may link math"),
        ("a library without its ALIAS target", "lib/vehicle/CMakeLists.txt",
         "add_library(ridesense_vehicle x.cpp)\n", "lib/vehicle/CMakeLists.txt: no add_library("
         "ridesense::vehicle ALIAS"),
        ("an app links a target of no layer", "apps/CMakeLists.txt",
         "target_link_libraries(tool PRIVATE ridesense::nothing)\n",
         "apps/CMakeLists.txt:1: links ridesense::nothing, which is the target of no layer"),
        ("a folder of lib/ without a row", "lib/extra/x.h", "#pragma once\n",
         "lib/extra: a folder of lib/ without a row"),
        ("the table lets a layer include a higher one", DOC,
         SELF_TEST_DOC.replace("| vehicle | `lib/vehicle` | `ridesense::vehicle` | math |",
                               "| vehicle | `lib/vehicle` | `ridesense::vehicle` | math, pipeline |"),
         "docs/architecture.md:8: layer vehicle may include pipeline, which is not below it"),
    ]
    failures = 0
    for case in cases:
        what, rel, text = case[0], case[1], case[2]
        expected = case[3] if len(case) > 3 else None
        with tempfile.TemporaryDirectory(prefix="ridesense_layers_") as root:
            good_tree(root)
            if rel:
                write(root, rel, text)
            problems, _ = check_tree(root)
        if expected is None:
            ok = problems == []
        else:
            ok = len(problems) == 1 and problems[0].startswith(expected)
        print(f"{'ok  ' if ok else 'FAIL'} {what}")
        if not ok:
            failures += 1
            print(f"     expected: {expected or 'no problem'}")
            for p in problems or ["(no problem found)"]:
                print(f"     found:    {p}")
    print(f"self-test: {len(cases) - failures} of {len(cases)} cases as expected")
    return 1 if failures else 0


def main(argv):
    if len(argv) == 2 and argv[1] == "--self-test":
        return self_test()
    if len(argv) != 2 or argv[1].startswith("-"):
        print(__doc__.strip().split("\n\n")[0], file=sys.stderr)
        return 2
    try:
        problems, counts = check_tree(argv[1])
    except TableError as e:
        print(f"layers_check: {e}", file=sys.stderr)
        return 2
    for p in problems:
        print(p)
    summary = (f"{counts['files']} files, {counts['includes']} includes of a folder and "
               f"{counts['link lines']} link lines checked against {counts['layers']} layers")
    if problems:
        print(f"layers_check: FAILED: {len(problems)} against the layer table ({summary})")
        return 1
    print(f"layers_check: OK ({summary})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
