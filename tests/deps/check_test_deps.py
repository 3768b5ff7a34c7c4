#!/usr/bin/python3
"""Fails when a test or an example uses a Python module or a program that
`scripts/setup-deps --test` does not install.

A fresh machine has the base system and what setup-deps installs, nothing else; a machine that kept
packages from earlier work passes tests that a fresh one fails. So this check does not ask what is
installed here: it asks which Debian package each module and program comes from, and whether that
package is in setup-deps' lists (build + run + test), pulled in by one of them (their Depends and
Pre-Depends, recursively), or part of every Debian system (Essential, or of priority required or
important, which debootstrap installs).

What it reads (files under tests/ and examples/, and under bench/ against the bench list too):
  - Python imports: `import a, b` and `from a import ...` lines in .py files and in shell scripts
    (here-documents, `python3 -c '...'`), top-level names only. The standard library and the
    project's own modules (a .py file or folder of that name in the repository, such as the
    generated `tensorflow` package of lib/eq/dataset/proto) are skipped. A module that is not
    installed here cannot be traced to its package: for the tests and examples that fails the
    check, naming where it is imported (setup-deps --test has run before the tests); for the
    benchmarks it is listed as not checked (make bench installs their packages itself).
  - Programs: the words in command position of shell scripts (a line's first word, after |, &&,
    ||, ;, $(, `then`, `do`, `exec`, `command -v`) that this machine resolves to a file; the
    project's own tools are skipped. A program missing here is caught when its test skips (and a
    skip fails CI: tests/allowed-skips.txt).

Usage: check_test_deps.py [--setup-deps FILE] [SOURCE_DIR] (FILE: another copy of the lists, for
the check's own test). Exit 0 when everything is covered, 1 with one line per
module or program that is not, 2 when the check itself cannot run (no dpkg, no apt-cache).
"""

import os
import re
import shutil
import subprocess
import sys
from importlib import util as import_util

ARGS = sys.argv[1:]
SETUP_DEPS = None
if ARGS[:1] == ["--setup-deps"] and len(ARGS) >= 2:
    SETUP_DEPS, ARGS = ARGS[1], ARGS[2:]
ROOT = os.path.abspath(ARGS[0] if ARGS else os.path.join(os.path.dirname(__file__), "..", ".."))

IMPORT_LINE = re.compile(r"^\s*(?:from\s+([A-Za-z_]\w*)[\w.]*\s+import\b|import\s+([A-Za-z_][\w., \t]*))", re.M)
INLINE_IMPORT = re.compile(r"""-c\s+["']\s*(?:from\s+([A-Za-z_]\w*)|import\s+([A-Za-z_][\w., \t]*))""")
COMMAND_START = re.compile(r"(?:^|[|;&(`]|\$\(|\bthen\b|\bdo\b|\belse\b|\bexec\b|\bcommand\s+-v\b|\btimeout\s+\S+|\bnice\b)[ \t]*([A-Za-z][\w.+-]*)(?=[ \t;|&)]|$)", re.M)
# Scripts that regenerate committed fixtures or train shipped models: run by hand, not by the tests.
GENERATORS = re.compile(r"^(make_fixtures|train_)")
# A line that marks its program optional (the script works without it): "# deps: optional".
OPTIONAL = "deps: optional"


def fail_to_run(message):
    print("check_test_deps: " + message, file=sys.stderr)
    sys.exit(2)


def run(args):
    return subprocess.run(args, capture_output=True, text=True).stdout


def setup_lists():
    """The packages of setup-deps' lists, by name: build, run, test, bench."""
    text = open(SETUP_DEPS or os.path.join(ROOT, "scripts", "setup-deps")).read()
    lists = {}
    for name in ("build", "run", "test", "bench"):
        match = re.search(r'^%s="([^"]*)"' % name, text, re.M)
        lists[name] = set(match.group(1).replace("\\\n", " ").split()) if match else set()
    return lists


def closure(packages):
    """The packages `packages` pull in through Depends and Pre-Depends, recursively (their
    alternatives and the providers of virtual packages included)."""
    out = run(["apt-cache", "depends", "--recurse", "--no-recommends", "--no-suggests",
               "--no-conflicts", "--no-breaks", "--no-replaces", "--no-enhances"] + sorted(packages))
    reached = set(packages)
    for line in out.splitlines():
        stripped = line.strip().lstrip("|")
        if not line.startswith(" "):
            reached.add(line.strip().strip("<>"))
        elif stripped.startswith(("Depends:", "PreDepends:")):
            reached.add(stripped.split(":", 1)[1].strip().strip("<>"))
        elif not stripped.endswith(":") and ":" not in stripped:
            reached.add(stripped.strip("<>"))  # a provider listed under a virtual package
    return {p.split(":")[0] for p in reached}  # arch qualifiers (libc6:amd64) dropped


def base_system():
    """Packages every Debian 12 system has: Essential, or priority required or important."""
    out = run(["dpkg-query", "-W", "-f=${Package} ${Essential} ${Priority}\n"])
    base = set()
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and ("yes" in parts[1:] or parts[-1] in ("required", "important")):
            base.add(parts[0])
    return base


_OWNERS = {}


def owner(path):
    """The Debian package that owns `path`, or "": from dpkg's file lists, read once. On a merged-/usr
    system /bin/x is /usr/bin/x, and dpkg knows the file by the name its package gave it."""
    if not _OWNERS:
        info = "/var/lib/dpkg/info"
        for name in os.listdir(info):
            if name.endswith(".list"):
                package = name[:-5].split(":")[0]
                with open(os.path.join(info, name), errors="replace") as listed:
                    for line in listed:
                        _OWNERS.setdefault(line.rstrip("\n"), package)
    for candidate in (path, os.path.realpath(path)):
        for form in (candidate, re.sub(r"^/usr/(bin|sbin|lib)/", r"/\1/", candidate),
                     re.sub(r"^/(bin|sbin|lib)/", r"/usr/\1/", candidate)):
            if form in _OWNERS:
                return _OWNERS[form]
    return ""


def files(under, suffixes):
    for top in under:
        for folder, dirs, names in os.walk(os.path.join(ROOT, top)):
            dirs[:] = [d for d in dirs if d not in ("out", "__pycache__") and not d.startswith(".")]
            for name in sorted(names):
                if name.endswith(suffixes):
                    yield os.path.join(folder, name)


def local_names():
    names = set()
    for folder, dirs, found in os.walk(ROOT):
        dirs[:] = [d for d in dirs if not d.startswith(".") and not d.startswith("build")]
        names.update(d for d in dirs)
        names.update(n[:-3] for n in found if n.endswith(".py"))
    return names


def imports(path):
    text = open(path, errors="replace").read()
    found = []
    for pattern in (IMPORT_LINE, INLINE_IMPORT):
        for match in pattern.finditer(text):
            line = text.count("\n", 0, match.start()) + 1
            if match.group(1):
                found.append((match.group(1), line))
            else:
                for part in match.group(2).split(","):
                    words = part.split()
                    if words:
                        found.append((words[0].split(".")[0], line))
    return found


def programs(path):
    text = open(path, errors="replace").read()
    text = "\n".join("" if OPTIONAL in line else line for line in text.split("\n"))
    # Comments and the bodies of here-documents are not commands.
    text = re.sub(r"<<-?\s*'?(\w+)'?.*?^\s*\1\s*$", "", text, flags=re.M | re.S)
    text = re.sub(r"(^|\s)#.*$", r"\1", text, flags=re.M)
    found = []
    for match in COMMAND_START.finditer(text):
        found.append((match.group(1), text.count("\n", 0, match.start()) + 1))
    return found


def main():
    if not shutil.which("dpkg") or not shutil.which("apt-cache"):
        fail_to_run("needs dpkg and apt-cache (a Debian system)")
    lists = setup_lists()
    tested = lists["build"] | lists["run"] | lists["test"]
    if not lists["test"]:
        fail_to_run("no test=\"...\" list in scripts/setup-deps")
    covered_test = closure(tested) | base_system()
    covered_bench = covered_test | closure(lists["bench"])
    local = local_names()
    stdlib = set(sys.stdlib_module_names) | set(sys.builtin_module_names)
    problems = []
    unchecked = []  # modules of the benchmarks that are not installed here
    seen = set()

    def check_package(what, where, package, covered, list_name):
        if not package:
            problems.append("%s: %s is not from a Debian package" % (where, what))
        elif package not in covered:
            problems.append("%s: %s comes from %s, which scripts/setup-deps --%s does not install"
                            % (where, what, package, list_name))

    for top, covered, list_name in ((("tests", "examples"), covered_test, "test"),
                                    (("bench",), covered_bench, "bench")):
        for path in files(top, (".py", ".sh", ".inc")):
            rel = os.path.relpath(path, ROOT)
            if GENERATORS.match(os.path.basename(path)):
                continue
            for module, line in imports(path):
                if module in stdlib or module in local or module == "__future__":
                    continue
                key = (module, list_name)
                if key in seen:
                    continue
                seen.add(key)
                where = "%s:%d" % (rel, line)
                try:
                    spec = import_util.find_spec(module)
                except (ImportError, ValueError):
                    spec = None
                origin = spec.origin if spec else None
                if spec is not None and not origin and spec.submodule_search_locations:
                    origin = list(spec.submodule_search_locations)[0]  # a namespace package
                if not origin:
                    if list_name == "bench":
                        unchecked.append(module)  # make bench installs what it needs first
                        continue
                    problems.append("%s: the Python module %s is not installed (which Debian package "
                                    "has it? add that package to scripts/setup-deps)" % (where, module))
                    continue
                check_package("the Python module " + module, where, owner(origin), covered, list_name)
            if not path.endswith((".sh", ".inc")):
                continue
            for program, line in programs(path):
                if program.startswith("eq-") or (program, list_name) in seen:
                    continue
                resolved = shutil.which(program)
                if not resolved or not os.path.isabs(resolved):
                    continue  # a builtin, a keyword, a function, or not here (its test skips)
                seen.add((program, list_name))
                check_package("the program " + program, "%s:%d" % (rel, line), owner(resolved),
                              covered, list_name)
    for problem in problems:
        print(problem)
    if problems:
        print("check_test_deps: %d module(s) or program(s) that a fresh machine would lack after "
              "scripts/setup-deps" % len(problems), file=sys.stderr)
        return 1
    print("check_test_deps: every module and program the tests, examples and benchmarks use comes "
          "from setup-deps' packages or the base system (%d packages covered)" % len(covered_test))
    if unchecked:
        print("check_test_deps: not checked, as not installed here (scripts/setup-deps --bench "
              "installs the benchmarks' packages): %s" % ", ".join(sorted(unchecked)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
