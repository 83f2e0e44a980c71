#!/usr/bin/env python3
"""Function length check: no function body longer than its folder's limit.

Universal Ctags (Debian package universal-ctags) parses the C++ sources and gives each
function's first and last line; a function's length is end - start + 1, its signature and
closing brace included. A lambda counts towards the function that holds it (it is part of
that function's reading), so lambdas are not measured on their own, except one at
namespace scope, which is measured like a function.

Limits by top-level folder (the firmware and its HAL are read on a robot's schedule; tools
and the simulator carry more plumbing):
  firmware/, hal/      80 lines
  tools/, sim_hal/    120 lines

A function over its limit fails the check unless the exceptions file names it as
`path<TAB or spaces>function<spaces>reason`, one per line ('#' starts a comment). The
function is its ctags scope-qualified name without namespaces' anonymous parts, for example
`parallax::hil::run_mission` or `Trainer::train`; a name that ends with the plain function
name is matched by that too. An exception that no longer matches an over-long function is
reported as stale and fails the check, so the list cannot outlive its reasons.

Usage: check_function_length.py ROOT [--exceptions FILE] [--list] [--limit-all N]
  --list          print every function over its limit (listed or not), longest first
  --limit-all N   one limit N for every scanned folder (the self-test uses it)
  --dirs D...     folders to scan (default: firmware hal tools sim_hal)
Exit 0 when every over-long function is listed, 1 otherwise, 2 when ctags is missing.
"""

import argparse
import json
import re
import os
import shutil
import subprocess
import sys

LIMITS = {"firmware": 80, "hal": 80, "tools": 120, "sim_hal": 120}
DEFAULT_DIRS = ["firmware", "hal", "tools", "sim_hal"]
CXX_SUFFIXES = (".cpp", ".hpp", ".h", ".cc", ".cxx", ".hh", ".inl")


def clean_scope(scope):
    """Drops ctags' generated names of anonymous namespaces and lambdas from a scope."""
    parts = [p for p in scope.split("::") if p and not p.startswith("__anon")]
    return "::".join(parts)


def measure(root, dirs):
    files = []
    for d in dirs:
        top = os.path.join(root, d)
        for dirpath, dirnames, filenames in os.walk(top):
            dirnames[:] = sorted(n for n in dirnames if not n.startswith("."))
            for f in sorted(filenames):
                if f.endswith(CXX_SUFFIXES):
                    files.append(os.path.relpath(os.path.join(dirpath, f), root))
    if not files:
        return []
    out = subprocess.run(
        ["ctags", "--output-format=json", "--fields=+neZK", "--language-force=C++",
         "--kinds-C++=f", "-L", "-", "-o", "-"],
        cwd=root, input="\n".join(files), capture_output=True, text=True, check=True).stdout
    funcs = []
    for line in out.splitlines():
        tag = json.loads(line)
        if tag.get("_type") != "tag" or "end" not in tag:
            continue
        scope = tag.get("scope", "")
        name = tag["name"]
        if name.startswith("__anon"):
            # A lambda: measured with its enclosing function, unless it has none.
            if tag.get("scopeKind") == "function":
                continue
            name = "<lambda>"
        qual = clean_scope(scope)
        qual = f"{qual}::{name}" if qual else name
        length = int(tag["end"]) - int(tag["line"]) + 1
        funcs.append({"path": tag["path"], "name": qual, "line": int(tag["line"]),
                      "length": length, "end": int(tag["end"])})
    by_file = {}
    for fn in funcs:
        by_file.setdefault(fn["path"], []).append((fn["line"], fn["end"]))
    for path in files:
        funcs.extend(untagged_blocks(root, path, by_file.get(path, [])))
    return funcs


def strip_code(text):
    """Blanks comments, string and character literals (keeping newlines) so braces in them
    do not count."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == 'R' and text.startswith('R"', i) and (i == 0 or not text[i - 1].isalnum()):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            end = text.find(")" + (m.group(1) if m else "") + '"', i)
            j = n if end < 0 else end + len(m.group(1) if m else "") + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'" and not (c == "'" and i > 0 and text[i - 1].isalnum()):
            # A quote after a digit or letter is a digit separator (1'000), not a literal.
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        else:
            out.append(c)
            i += 1
    # Preprocessor lines (with their continuations) are not code either.
    return re.sub(r"(?m)^[ \t]*#(?:[^\n]*\\\n)*[^\n]*", lambda m: re.sub(r"[^\n]", " ", m.group(0)),
                  "".join(out))


SCOPE_HEADER = re.compile(r"^\s*(template\s*<.*>\s*)?(namespace|class|struct|union|enum|extern)\b",
                          re.S)


FUNCTION_HEADER = re.compile(
    r"\)\s*((const|noexcept|override|final|mutable|&|&&)\s*|->\s*[\w:<>,\s\*&]+)*$")


def untagged_blocks(root, path, tagged):
    """Function-like brace blocks that ctags did not tag and that no tagged function holds:
    ctags 5.9 misses, for example, a template whose return type is a template parameter.
    A block's length here runs from its opening brace's line, a lower bound."""
    with open(os.path.join(root, path), encoding="utf-8", errors="replace") as f:
        code = strip_code(f.read())
    found = []
    stack = []  # (line of '{', header text before it)
    line, last_stop = 1, 0
    for i, c in enumerate(code):
        if c == "\n":
            line += 1
        elif c == "{":
            stack.append((line, code[last_stop:i]))
            last_stop = i + 1
        elif c == "}":
            if stack:
                start, header = stack.pop()
                inside = any(a <= start and line <= b for a, b in tagged)
                if (not inside and FUNCTION_HEADER.search(header) and not SCOPE_HEADER.match(header)
                        and "=" not in header.split("(", 1)[0]):
                    name = re.findall(r"([~\w:]+)\s*\(", header)
                    found.append({"path": path, "name": name[0] if name else "<block>",
                                  "line": start, "length": line - start + 1})
            last_stop = i + 1
        elif c == ";":
            last_stop = i + 1
    return found


def read_exceptions(path):
    entries = []
    if not path or not os.path.exists(path):
        return entries
    with open(path, encoding="utf-8") as f:
        for n, raw in enumerate(f, 1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            fields = line.split(None, 2)
            if len(fields) < 3:
                sys.exit(f"{path}:{n}: expected 'path function reason', got: {raw.rstrip()}")
            entries.append({"path": fields[0], "name": fields[1], "reason": fields[2],
                            "where": f"{path}:{n}", "used": False})
    return entries


def name_matches(listed, qual):
    return qual == listed or qual.endswith("::" + listed)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root")
    ap.add_argument("--exceptions")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--limit-all", type=int)
    ap.add_argument("--dirs", nargs="+", default=DEFAULT_DIRS)
    args = ap.parse_args()
    if shutil.which("ctags") is None:
        print("ctags not found: install universal-ctags (tools/parallax setup does)")
        return 2
    root = os.path.abspath(args.root)
    funcs = measure(root, args.dirs)
    exceptions = read_exceptions(args.exceptions)

    over = []
    for fn in funcs:
        top = fn["path"].split(os.sep, 1)[0]
        limit = args.limit_all or LIMITS.get(top, 80)
        if fn["length"] > limit:
            fn["limit"] = limit
            over.append(fn)
    over.sort(key=lambda f: (-f["length"], f["path"], f["line"]))

    failures = []
    for fn in over:
        hit = next((e for e in exceptions
                    if e["path"] == fn["path"] and name_matches(e["name"], fn["name"])), None)
        if hit:
            hit["used"] = True
            fn["listed"] = hit["reason"]
        else:
            failures.append(fn)
    stale = [e for e in exceptions if not e["used"]]

    if args.list:
        for fn in over:
            mark = "listed" if "listed" in fn else "OVER"
            print(f"{fn['length']:5d} > {fn['limit']:3d}  {mark:6s}  "
                  f"{fn['path']}:{fn['line']}  {fn['name']}")
    for fn in failures:
        print(f"{fn['path']}:{fn['line']}: {fn['name']} is {fn['length']} lines "
              f"(limit {fn['limit']}): split it into named steps, or list it with its reason "
              f"in the exceptions file")
    for e in stale:
        print(f"{e['where']}: stale exception {e['path']} {e['name']}: no such function over "
              f"its limit; remove the line")
    listed = len(over) - len(failures)
    print(f"function length: {len(funcs)} functions in {', '.join(args.dirs)}; "
          f"{len(over)} over the limit ({listed} listed as exceptions, {len(failures)} not); "
          f"{len(stale)} stale exceptions")
    return 1 if failures or stale else 0


if __name__ == "__main__":
    sys.exit(main())
