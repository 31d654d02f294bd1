#!/usr/bin/env python3
"""The repository's rules, checked on every file git tracks (docs/architecture.md):

  include      a file in engine/<module>/ includes a module it may not depend on (MODULES
               below), or src/ or tests/; a module missing from MODULES
  third-party  a library's header outside its home (THIRD_PARTY below)
  length       a file in engine/ or src/ longer than MAX_LINES lines
  outside      a path outside the repository (the shared folder, the work folder, a home folder)
  dead-link    a markdown link to a file that does not exist
  dead-ref     in a document or a code comment: `see FILE`, a path from the repository's root,
               or a NAME.md that names no tracked file
  tracker      a code comment that cites a tracker number (the word issue, or a #, before a
               number); a ticket of another project cited by its URL is fine
  table        docs/architecture.md's module table and MODULES disagree

A path that git ignores (a build output, a fetched panorama) counts as existing.

usage: check_repo.py [ROOT]      (ROOT: the checkout, default: the one holding this script)
Prints one line per violation, FILE:LINE: RULE: message; exit status 0 when there is none,
1 when there are, 2 on a usage error.
"""
import io
import os
import re
import subprocess
import sys
import tokenize

# ---- The rules' tables -------------------------------------------------------------------------

# Each engine module and the modules it may include directly; it may also include what those
# may include. The same table is in docs/architecture.md (rule "table" keeps the two equal).
MODULES = {
    "geometry": [],
    "io": [],
    "diag": [],
    "maps": ["geometry", "io", "diag"],
    "scene": ["maps", "diag"],
    "render": ["maps", "diag"],
    "tour": ["render", "diag"],
    "play": ["tour"],
    "author": ["tour"],
}

# (library, pattern of its include paths, folders where it may be included)
THIRD_PARTY = [
    ("OpenImageIO", re.compile(r"^OpenImageIO/"), ("engine/io/",)),
    ("GLFW", re.compile(r"^GLFW/"), ("src/viewer/",)),
    ("OpenGL", re.compile(r"^(GL|GLES\d*|OpenGL|glad|epoxy)/"), ("src/viewer/",)),
    ("Dear ImGui", re.compile(r"^(imgui[\w.]*|backends/imgui\w*\.h)$"), ("src/viewer/",)),
]

MAX_LINES = 600
ROOT_DIRS = ("engine", "src", "tests", "tools", "docs", "tours", ".ci")
ARCHITECTURE = "docs/architecture.md"

# Written in pieces so that this file does not match its own patterns.
_SLASH = "/"
OUTSIDE = [
    (re.compile(r"\.\./" + "shared\\b"), "the shared folder"),
    (re.compile(r"(?<![\w.])" + _SLASH + "work" + _SLASH), "the work folder"),
    (re.compile(r"(?<![\w.])" + _SLASH + "(home|Users)" + _SLASH + r"[\w.-]+"), "a home folder"),
    (re.compile(r"(?<![\w.])" + _SLASH + "root" + _SLASH), "a home folder"),
]
TRACKER = [
    re.compile(r"\b(issue|ticket|bug|tracker)s?\s*(no\.?\s*)?#?\s*\d+\b", re.IGNORECASE),
    re.compile(r"(?<![\w&#/])#\d+\b"),
]
URL = re.compile(r"\b[a-z][a-z0-9+.-]*://\S+", re.IGNORECASE)
MD_LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
EXTENSIONS = ("md|cpp|hpp|h|cc|py|sh|cmake|txt|yaml|yml|json|exr|png|svg|csv|supp|dict|tif|hdr")
SEE = re.compile(r"\bsee\s+`?((?:\.{1,2}/)?[\w.-]+(?:/[\w.-]+)*\.(?:" + EXTENSIONS + r"))\b`?")
ROOTED = re.compile(r"(?<![\w./-])((?:" + "|".join(re.escape(d) for d in ROOT_DIRS) +
                    r")/[\w.-]+(?:/[\w.-]+)*)")
MD_NAME = re.compile(r"(?<![\w./-])([\w-]+(?:\.[\w-]+)*\.md)\b")
# Words that stand for a name in a pattern (src/cmd_NAME.cpp, tests/tours/NAME.yaml).
PLACEHOLDER = re.compile(r"(^|[/_.-])(NAME|FILE|DIR|PATH|MODULE|TARGET|LAYOUT|STEP|KEY|N|X)"
                         r"([/_.-]|$)")
PATTERN_CHARS = tuple("<{*[$%")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')

CPP = (".cpp", ".hpp", ".h", ".cc", ".c", ".hh", ".inl")
HASH_COMMENTED = (".py", ".sh", ".cmake", ".yaml", ".yml", ".supp", ".dict", ".cfg")


# ---- Reading the tree ---------------------------------------------------------------------------

def tracked_files(root):
    out = subprocess.run(["git", "-C", root, "ls-files", "-z"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, check=False)
    if out.returncode != 0:
        raise SystemExit(f"check_repo: {root}: not a git checkout "
                         f"({out.stderr.decode(errors='replace').strip()})")
    return sorted(p for p in out.stdout.decode().split("\0") if p)


def ignored(root, paths):
    """The subset of `paths` that git ignores (build outputs, fetched files)."""
    if not paths:
        return set()
    out = subprocess.run(["git", "-C", root, "check-ignore", "--no-index", "--stdin"],
                         input="\n".join(paths).encode(), stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, check=False)
    return set(out.stdout.decode().split("\n")) - {""}


def read_text(root, path):
    try:
        with open(os.path.join(root, path), "rb") as f:
            data = f.read()
    except OSError:
        return None  # tracked but deleted in the work tree
    if b"\0" in data[:8192]:
        return None  # binary
    return data.decode("utf-8", errors="replace")


def language(path, text):
    base = os.path.basename(path)
    if path.endswith(CPP):
        return "cpp"
    if path.endswith(".md"):
        return "md"
    if base == "CMakeLists.txt" or path.endswith(".cmake"):
        return "cmake"
    if path.endswith(".py") or text.startswith("#!") and "python" in text.split("\n", 1)[0]:
        return "py"
    if path.endswith(HASH_COMMENTED) or text.startswith("#!") or base.startswith("."):
        return "hash"
    return None


# ---- Comments -------------------------------------------------------------------------------------

def cpp_comments(text):
    """(line, text) of every // and /* */ comment, skipping string and character literals."""
    out = []
    i, n, line = 0, len(text), 1
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append((line, text[i + 2:j]))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j
            for k, part in enumerate(text[i + 2:j].split("\n")):
                out.append((line + k, part))
            line += text.count("\n", i, j)
            i = j + 2
        elif text.startswith('R"', i) and _identifier_before(text, i) in ("", "u8", "u", "U", "L"):
            m = re.match(r'R"([^(\s]{0,16})\(', text[i:])
            if not m:
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i + m.end())
            end = n if end < 0 else end + len(m.group(1)) + 2
            line += text.count("\n", i, end)
            i = end
        elif c == '"' or (c == "'" and not _digit_separator(text, i)):
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            i = j + 1 if j < n and text[j] == c else j  # an unterminated literal ends its line
        else:
            i += 1
    return out


def _identifier_before(text, i):
    j = i
    while j > 0 and (text[j - 1].isalnum() or text[j - 1] == "_"):
        j -= 1
    return text[j:i]


def _digit_separator(text, i):
    """True when the ' at i is a C++14 digit separator (1'000'000), not a character literal."""
    j = i
    while j > 0 and (text[j - 1].isalnum() or text[j - 1] in "_."):
        j -= 1
    return j < i and text[j].isdigit()


def hash_comments(text, quotes_span_lines):
    """(line, text) of # comments, skipping quoted strings (shell, YAML, CMake, suppressions)."""
    out = []
    quote = None
    for lineno, raw in enumerate(text.split("\n"), 1):
        if not quotes_span_lines:
            quote = None
        k = 0
        while k < len(raw):
            ch = raw[k]
            if quote:
                if ch == "\\":
                    k += 1
                elif ch == quote:
                    quote = None
            elif ch in "\"'" and not (ch == "'" and quotes_span_lines):
                quote = ch
            elif ch == "#" and (k == 0 or raw[k - 1] in " \t(;"):
                out.append((lineno, raw[k + 1:]))
                break
            k += 1
    return out


def python_comments(text):
    """(line, text) of # comments and of triple-quoted strings (docstrings)."""
    out = []
    try:
        for tok in tokenize.generate_tokens(io.StringIO(text).readline):
            if tok.type == tokenize.COMMENT:
                out.append((tok.start[0], tok.string[1:]))
            elif tok.type == tokenize.STRING and re.match(r"^[a-zA-Z]*('''|\"\"\")", tok.string):
                for k, part in enumerate(tok.string.split("\n")):
                    out.append((tok.start[0] + k, part))
    except (tokenize.TokenError, IndentationError, SyntaxError):
        return hash_comments(text, False)
    return out


def comments(lang, text):
    if lang == "cpp":
        return cpp_comments(text)
    if lang == "py":
        return python_comments(text)
    if lang == "cmake":
        return hash_comments(text, True)
    if lang == "hash":
        return hash_comments(text, False)
    return []


# ---- The checks -----------------------------------------------------------------------------------

class Checker:
    def __init__(self, root):
        self.root = root
        self.files = tracked_files(root)
        self.tracked = set(self.files)
        self.dirs = {os.path.dirname(p) for p in self.files}
        for d in list(self.dirs):
            while d:
                d = os.path.dirname(d)
                self.dirs.add(d)
        self.basenames = {os.path.basename(p) for p in self.files}
        self.violations = []
        self.pending = []  # (path, line, rule, message, candidate paths): decided after git

    def report(self, path, line, rule, message):
        self.violations.append((path, line, rule, message))

    def exists(self, candidates):
        """Some candidate is tracked (file or folder); the ignored ones are decided in run()."""
        return any(os.path.normpath(c) in self.tracked or os.path.normpath(c) in self.dirs
                   for c in candidates)

    def closure(self, module):
        seen, todo = set(), list(MODULES.get(module, []))
        while todo:
            m = todo.pop()
            if m not in seen:
                seen.add(m)
                todo.extend(MODULES.get(m, []))
        return seen

    def check_includes(self, path, text):
        parts = path.split("/")
        in_engine = parts[0] == "engine" and len(parts) > 2
        module = parts[1] if in_engine else None
        in_product = parts[0] in ("engine", "src")  # tests may read images to check them
        if in_engine and module not in MODULES:
            self.report(path, 1, "include", f"module '{module}' is not in the dependency table "
                        "(tests/repo/check_repo.py MODULES, docs/architecture.md)")
            return
        allowed = self.closure(module) | {module} if in_engine else set()
        for lineno, raw in enumerate(text.split("\n"), 1):
            m = INCLUDE.match(raw)
            if not m:
                continue
            inc = m.group(2).strip()
            for lib, pattern, homes in THIRD_PARTY:
                if in_product and pattern.search(inc) and not path.startswith(homes):
                    self.report(path, lineno, "third-party",
                                f"includes {lib} ({inc}), which only {', '.join(homes)} may")
            if not in_engine:
                continue
            target = inc
            if m.group(1) == '"':  # a quoted include may be relative to the including file
                local = os.path.normpath(os.path.join(os.path.dirname(path), inc))
                if local in self.tracked or inc.startswith(("./", "../")):
                    target = local
            tparts = target.split("/")
            if tparts[0] in ("src", "tests"):
                self.report(path, lineno, "include", f"the engine includes {tparts[0]}/ ({inc})")
            elif tparts[0] == "engine" and len(tparts) > 2 and tparts[1] not in allowed:
                deps = ", ".join(sorted(allowed - {module})) or "no other module"
                self.report(path, lineno, "include",
                            f"module '{module}' includes '{tparts[1]}' ({inc}); it may include "
                            f"{deps}")

    def check_length(self, path, text):
        if path.split("/")[0] in ("engine", "src"):
            n = text.count("\n") + (0 if text.endswith("\n") or not text else 1)
            if n > MAX_LINES:
                self.report(path, MAX_LINES + 1, "length", f"{n} lines, more than {MAX_LINES}")

    def check_outside(self, path, text):
        for lineno, raw in enumerate(text.split("\n"), 1):
            for pattern, what in OUTSIDE:
                m = pattern.search(raw)
                if m:
                    self.report(path, lineno, "outside", f"'{m.group(0)}' points into {what}, "
                                "outside the repository")

    def check_references(self, path, lang, text):
        here = os.path.dirname(path)
        if lang == "md":
            spans = list(enumerate(text.split("\n"), 1))
            for lineno, raw in spans:
                for m in MD_LINK.finditer(raw):
                    target = m.group(1)
                    if URL.match(target) or target.startswith(("#", "mailto:")):
                        continue
                    target = target.split("#", 1)[0].split("?", 1)[0]
                    if target:
                        self.pending.append((path, lineno, "dead-link",
                                             f"link to '{target}', which does not exist",
                                             [os.path.join(here, target)]))
        else:
            spans = comments(lang, text)
        for lineno, raw in spans:
            raw = URL.sub(" ", raw)
            if lang == "md":
                raw = MD_LINK.sub(" ", raw)
            for m in SEE.finditer(raw):
                ref = m.group(1)
                cands = [os.path.join(here, ref), ref]
                if "/" not in ref and ref in self.basenames:
                    continue
                self.pending.append((path, lineno, "dead-ref",
                                     f"'see {ref}': no such file in the repository", cands))
            for m in ROOTED.finditer(raw):
                ref = m.group(1).rstrip(".")
                if PLACEHOLDER.search(ref) or raw[m.end():m.end() + 1] in PATTERN_CHARS:
                    continue  # src/cmd_NAME.cpp, src/cmd_<name>.cpp, input.{hpp,cpp}: patterns
                self.pending.append((path, lineno, "dead-ref",
                                     f"'{ref}': no such file or folder in the repository", [ref]))
            for m in MD_NAME.finditer(raw):
                name = m.group(1)
                if name in self.basenames or PLACEHOLDER.search(name):
                    continue
                self.report(path, lineno, "dead-ref",
                            f"'{name}': no file of that name in the repository")

    def check_tracker(self, path, lang, text):
        for lineno, raw in comments(lang, text):
            raw = URL.sub(" ", raw)
            for pattern in TRACKER:
                m = pattern.search(raw)
                if m:
                    self.report(path, lineno, "tracker",
                                f"'{m.group(0).strip()}' cites a tracker number in a comment "
                                "(say what the code does; cite another project's ticket by URL)")
                    break

    def check_table(self):
        text = read_text(self.root, ARCHITECTURE) if ARCHITECTURE in self.tracked else None
        if text is None:
            self.report(ARCHITECTURE, 1, "table", "missing: the module table lives there")
            return
        found = {}
        for lineno, raw in enumerate(text.split("\n"), 1):
            cells = [c.strip() for c in raw.strip().strip("|").split("|")]
            if len(cells) < 3 or not raw.lstrip().startswith("|"):
                continue
            m = re.fullmatch(r"`(\w+)`", cells[0])
            if not m:
                continue
            deps = set(re.findall(r"`(\w+)`", cells[-1]))
            found[m.group(1)] = (lineno, deps)
        for module, deps in MODULES.items():
            if module not in found:
                self.report(ARCHITECTURE, 1, "table", f"no row for module '{module}'")
            elif found[module][1] != set(deps):
                self.report(ARCHITECTURE, found[module][0], "table",
                            f"'{module}' may include {sorted(found[module][1])} here, "
                            f"{sorted(deps)} in tests/repo/check_repo.py")
        for module, (lineno, _) in found.items():
            if module not in MODULES:
                self.report(ARCHITECTURE, lineno, "table",
                            f"module '{module}' is not in tests/repo/check_repo.py")

    def run(self):
        for path in self.files:
            text = read_text(self.root, path)
            if text is None:
                continue
            lang = language(path, text)
            self.check_outside(path, text)
            self.check_length(path, text)
            if lang == "cpp":
                self.check_includes(path, text)
            if lang:
                self.check_references(path, lang, text)
            if lang and lang != "md":
                self.check_tracker(path, lang, text)
        self.check_table()
        missing = [p for p in self.pending if not self.exists(p[4])]
        candidates = sorted({os.path.normpath(c) for p in missing for c in p[4]})
        ign = ignored(self.root, candidates)
        for path, line, rule, message, cands in missing:
            if not any(os.path.normpath(c) in ign for c in cands):
                self.report(path, line, rule, message)
        return sorted(set(self.violations))


def main(argv):
    if len(argv) > 2 or (len(argv) == 2 and argv[1] in ("-h", "--help")):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    here = os.path.dirname(os.path.abspath(__file__))
    root = argv[1] if len(argv) == 2 else os.path.dirname(os.path.dirname(here))
    if not os.path.isdir(root):
        print(f"check_repo: {root}: no such folder", file=sys.stderr)
        return 2
    checker = Checker(root)
    violations = checker.run()
    for path, line, rule, message in violations:
        print(f"{path}:{line}: {rule}: {message}")
    if violations:
        print(f"check_repo: {len(violations)} violations in {len(checker.files)} tracked files",
              file=sys.stderr)
        return 1
    print(f"check_repo: {len(checker.files)} tracked files, no violation", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
