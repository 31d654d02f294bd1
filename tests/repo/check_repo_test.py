#!/usr/bin/env python3
"""Self-test of check_repo.py: a small clean repository made at test time must pass, and each
rule, broken once in a copy of it, must fail with exactly that rule on exactly that file.

usage: check_repo_test.py      (exit status 0 when every case behaves, 1 otherwise)
"""
import os
import shutil
import subprocess
import sys
import tempfile

CHECK = os.path.join(os.path.dirname(os.path.abspath(__file__)), "check_repo.py")

# Outside paths, written in pieces so that this file does not match the patterns it tests.
SHARED = ".." + "/shared"
WORK = "/" + "work" + "/"
HOME = "/" + "home" + "/alice/"

ARCHITECTURE = """# Architecture

| module | owns | may include |
|---|---|---|
| `geometry` | directions | std, GLM |
| `io` | files | std, OpenImageIO |
| `diag` | diagnostics | std, yaml-cpp |
| `maps` | maps | `geometry`, `io`, `diag` |
| `scene` | scenes | `maps`, `diag` |
| `render` | the ray caster | `maps`, `diag` |
| `tour` | tours | `render`, `diag` |
| `play` | scripts | `tour` |
| `author` | imports | `tour` |

See [the geometry](geometry.md#layouts) and [the code](../engine/geometry/a.hpp).
"""

# The clean tree: every rule has something nearby that it must accept.
CLEAN = {
    ".gitignore": "/build/\n/tours/outdoors/source/\n",
    "docs/architecture.md": ARCHITECTURE,
    "docs/geometry.md": "# Geometry\n\nA fetched file: `tours/outdoors/source/courtyard.exr`; "
                        "a pattern: `src/cmd_<name>.cpp`, `src/cmd_NAME.cpp`; "
                        "see engine/geometry/a.hpp and [web](https://example.org/x.md).\n",
    "engine/geometry/a.hpp": "// Frame and angles (docs/geometry.md, \"Layouts\"); see a.cpp.\n"
                             "#pragma once\n#include <glm/glm.hpp>\n",
    "engine/geometry/a.cpp": '#include "engine/geometry/a.hpp"\n'
                             '// Upstream bug: https://github.com/o/r/issues/12 (a URL is fine).\n'
                             'const char* s = "issue 12 // not a comment";\n'
                             "const char* r = R\"x(see missing.cpp, #12)x\";\n"
                             "const long n = 1'000'000;  // digit separators are no literal\n"
                             'char q = \'"\';\n',
    "engine/io/image.cpp": "#include <OpenImageIO/imageio.h>\n",
    "engine/maps/m.cpp": '#include "engine/geometry/a.hpp"\n#include "engine/io/x.hpp"\n',
    "engine/scene/s.cpp": '#include "engine/geometry/a.hpp"  // through maps\n'
                          '#include "engine/maps/m.hpp"\n#include "../maps/m.hpp"\n',
    "engine/tour/t.cpp": '#include "engine/render/r.hpp"\n#include "engine/diag/d.hpp"\n',
    "engine/play/p.cpp": '#include "engine/tour/t.hpp"\n#include "engine/geometry/a.hpp"\n',
    "src/big.cpp": "// line\n" * 600,
    "src/viewer/w.cpp": "#include <GLFW/glfw3.h>\n#include <GL/gl.h>\n#include <imgui.h>\n",
    "tests/maps/t_test.cpp": '#include <OpenImageIO/imageio.h>  // tests read images\n'
                             'const char* p = "tests/tours/no-such-file.yaml";\n',
    "tests/CMakeLists.txt": "# One executable per module (tests/maps).\n"
                            'set(X "#1 in a string")\n',
    "tools/gen.py": '#!/usr/bin/python3\n"""Generates a tour (see docs/geometry.md)."""\n'
                    "x = 1  # a comment\n",
    "tools/run.sh": "#!/bin/sh\n# Runs the tools (tools/gen.py).\n[ $# -eq 0 ] || echo \"#5\"\n",
}

# (name, files to write or replace, expected violations as (rule, path))
CASES = [
    ("upward include", {"engine/maps/bad.cpp": '#include "engine/scene/s.hpp"\n'},
     {("include", "engine/maps/bad.cpp")}),
    ("sideways include", {"engine/render/bad.cpp": '#include "engine/scene/s.hpp"\n'},
     {("include", "engine/render/bad.cpp")}),
    ("relative include", {"engine/maps/rel.cpp": '#include "../scene/s.hpp"\n'},
     {("include", "engine/maps/rel.cpp")}),
    ("engine includes src", {"engine/geometry/b.cpp": '#include "src/cli.hpp"\n'},
     {("include", "engine/geometry/b.cpp")}),
    ("module not in the table", {"engine/extra/e.cpp": "int e;\n"},
     {("include", "engine/extra/e.cpp")}),
    ("GLFW outside the viewer", {"src/cmd_x.cpp": "#include <GLFW/glfw3.h>\n"},
     {("third-party", "src/cmd_x.cpp")}),
    ("OpenGL in the engine", {"engine/render/gl.cpp": "#include <GL/gl.h>\n"},
     {("third-party", "engine/render/gl.cpp")}),
    ("OpenImageIO outside io", {"engine/maps/img.cpp": "#include <OpenImageIO/imageio.h>\n"},
     {("third-party", "engine/maps/img.cpp")}),
    ("601 lines", {"engine/geometry/long.cpp": "int x;\n" * 601},
     {("length", "engine/geometry/long.cpp")}),
    ("the shared folder", {"docs/m.md": f"Run it on {SHARED}/data/x.exr.\n"},
     {("outside", "docs/m.md")}),
    ("the work folder", {"tests/u.hpp": f'const char* d = "{WORK}x";\n'},
     {("outside", "tests/u.hpp")}),
    ("a home folder", {"tools/h.sh": f"#!/bin/sh\ncp x {HOME}y\n"},
     {("outside", "tools/h.sh")}),
    ("dead markdown link", {"docs/l.md": "[team](TEAM.md#rules)\n"},
     {("dead-link", "docs/l.md")}),
    ("dead see FILE", {"engine/geometry/c.cpp": "// The math: see engine/geometry/gone.hpp.\n"},
     {("dead-ref", "engine/geometry/c.cpp")}),
    ("dead rooted path", {"tests/cli/x.cmake": "# Modules and rules (docs/TEAM.md).\n"},
     {("dead-ref", "tests/cli/x.cmake")}),
    ("dead bare md name", {"engine/geometry/d.hpp": "// Conventions: occ-geometry.md, layout 3.\n"},
     {("dead-ref", "engine/geometry/d.hpp")}),
    ("dead folder", {"engine/tour/e.cpp": "// One way (docs/style).\n"},
     {("dead-ref", "engine/tour/e.cpp")}),
    ("tracker: issue N", {"engine/geometry/e.cpp": "/* The camera (issue 12). */\n"},
     {("tracker", "engine/geometry/e.cpp")}),
    ("tracker: #N", {"src/f.cpp": "int f();  // Done for #12.\n"},
     {("tracker", "src/f.cpp")}),
    ("tracker in a docstring", {"tools/g.py": '"""Scale benchmark (Issue 5)."""\n'},
     {("tracker", "tools/g.py")}),
    ("tracker in CMake", {"tests/cli/y.cmake": 'set(A "x") # tests of issue 8\n'},
     {("tracker", "tests/cli/y.cmake")}),
    ("table disagrees", {"docs/architecture.md": ARCHITECTURE.replace(
        "| `render` | the ray caster | `maps`, `diag` |", "| `render` | the ray caster | `maps`, `tour` |")},
     {("table", "docs/architecture.md")}),
]


def make_repo(path, files):
    for name, text in files.items():
        full = os.path.join(path, name)
        os.makedirs(os.path.dirname(full), exist_ok=True)
        with open(full, "w") as f:
            f.write(text)
    subprocess.run(["git", "init", "-q", path], check=True)
    subprocess.run(["git", "-C", path, "add", "-A"], check=True)


def run_check(path):
    r = subprocess.run([sys.executable, CHECK, path], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, universal_newlines=True, check=False)
    found = set()
    for line in r.stdout.splitlines():
        file, _, rest = line.partition(":")
        rule = rest.split(": ", 2)[1] if rest.count(": ") >= 1 else "?"
        found.add((rule, file))
    return r.returncode, found, r.stdout + r.stderr


def main():
    failures = 0
    with tempfile.TemporaryDirectory(prefix="check_repo_test-") as tmp:
        clean = os.path.join(tmp, "clean")
        make_repo(clean, CLEAN)
        rc, found, out = run_check(clean)
        if rc != 0 or found:
            print(f"FAIL clean tree: exit {rc}, expected 0 and no violation\n{out}")
            failures += 1
        else:
            print("ok   clean tree passes")
        for k, (name, files, want) in enumerate(CASES):
            tree = os.path.join(tmp, f"case{k}")
            make_repo(tree, dict(CLEAN, **files))
            rc, found, out = run_check(tree)
            if rc != 1 or found != want:
                print(f"FAIL {name}: exit {rc}, violations {sorted(found)}, expected exit 1 "
                      f"and {sorted(want)}\n{out}")
                failures += 1
            else:
                print(f"ok   {name}: {sorted(want)[0][0]} on {sorted(want)[0][1]}")
        # A file on disk that git does not track is not a file of the repository.
        with open(os.path.join(clean, "docs/draft.md"), "w") as f:
            f.write("draft\n")
        with open(os.path.join(clean, "docs/geometry.md"), "a") as f:
            f.write("Notes: docs/draft.md.\n")
        subprocess.run(["git", "-C", clean, "add", "docs/geometry.md"], check=True)
        rc, found, out = run_check(clean)
        if rc != 1 or found != {("dead-ref", "docs/geometry.md")}:
            print(f"FAIL untracked file: exit {rc}, {sorted(found)}\n{out}")
            failures += 1
        else:
            print("ok   a reference to an untracked file is reported")
    print(f"check_repo_test: {len(CASES) + 2 - failures} of {len(CASES) + 2} cases pass")
    return 1 if failures else 0


if __name__ == "__main__":
    shutil.which("git") or sys.exit("check_repo_test: git is not installed")
    sys.exit(main())
