#!/usr/bin/env python3
"""check_layering.py ROOT LAYER...: the layers of docs/architecture.md, checked on the sources.

Each LAYER is NAME:FOLDER:ALLOWED (ALLOWED: comma-separated names of ours, or "-" for none), as the
root CMakeLists.txt lists them (the one table; CMake checks the same table against what each target
links). Fails, naming file and line, when
  * a library includes a header of ours it may not use (<tsfsl/OTHER/...> with OTHER not allowed),
    or test support ("support/...");
  * formats or math (which depend on nothing) include anything but the standard library and
    themselves, save the platform headers of PLATFORM_HEADERS;
  * a library's public headers are not all under FOLDER/include/tsfsl/NAME/ (one naming scheme:
    folder, target tsfsl::NAME and include path <tsfsl/NAME/...>);
  * any source of the project (tools, tests and bench included) includes <tsfsl/X/...> for an X
    that is no library (a stale include path).
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
SOURCES = {".hpp", ".cpp", ".h", ".inl"}
# The operating system's headers a library of no dependencies may name, each with its use: math's
# huge-page advice for big arrays (HugePages.hpp, guarded by __has_include). formats has none.
PLATFORM_HEADERS = {"math": {"sys/mman.h"}, "formats": {"unistd.h"}}


def sources(folder):
    return sorted(p for p in folder.rglob("*") if p.suffix in SOURCES and p.is_file())


def includes(path):
    for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        m = INCLUDE.match(line)
        if m:
            yield number, m.group(1), m.group(2)


def main():
    root = pathlib.Path(sys.argv[1])
    layers = {}
    for arg in sys.argv[2:]:
        name, folder, allowed = arg.split(":")
        layers[name] = (root / folder, set() if allowed == "-" else set(allowed.split(",")))
    problems = []

    for name, (folder, allowed) in layers.items():
        public = folder / "include" / "tsfsl"
        if public.is_dir():
            for entry in sorted(public.iterdir()):
                if entry.name != name:
                    problems.append(f"{entry}: public headers of tsfsl::{name} belong in {public / name}")
        for path in sources(folder):
            for number, kind, header in includes(path):
                where = f"{path.relative_to(root)}:{number}"
                m = re.match(r"tsfsl/(\w+)/", header)
                if m and m.group(1) != name and m.group(1) not in allowed:
                    problems.append(f"{where}: tsfsl::{name} may not include {header} "
                                    f"(it may use: {', '.join(sorted(allowed)) or 'nothing of ours'})")
                if header.startswith("support/"):
                    problems.append(f"{where}: a library includes test support {header}")
                if (not allowed and kind == "<" and not re.fullmatch(r"[a-z_]+", header)
                        and header not in PLATFORM_HEADERS.get(name, set())):
                    problems.append(f"{where}: tsfsl::{name} depends on nothing, yet includes <{header}>")

    # every source of the project: the libraries' folders (from the table) and their users
    folders = sorted({pathlib.Path(f).relative_to(root).parts[0] for f, _ in layers.values()}
                     | {"tools", "tests", "bench"})
    for folder in folders:
        for path in sources(root / folder):
            for number, _, header in includes(path):
                m = re.match(r"tsfsl/(\w+)/", header)
                if m and m.group(1) not in layers:
                    problems.append(f"{path.relative_to(root)}:{number}: {header}: no library "
                                    f"tsfsl::{m.group(1)} (libraries: {', '.join(layers)})")

    for p in problems:
        print(p)
    checked = sum(len(sources(f)) for f, _ in layers.values())
    print(f"{len(problems)} problem(s); {len(layers)} libraries, {checked} library sources checked")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
