#!/usr/bin/env python3
"""Holds a build's real dependency graph to the declared layer order (layers.txt).

Usage: check_layout.py SOURCE_DIR BUILD_DIR LAYERS_FILE GRAPHVIZ_DOT

What it reads, all produced by the build itself rather than by reading #include lines:
  * ninja's dependency log (`ninja -t deps`): every header each object was compiled with,
    as the compiler resolved it (relative paths, macro includes, any spelling);
  * the preprocessor's include tree (`-E` line markers, with each translation unit's own
    command from compile_commands.json): which file included which, so a header's own
    upward include is found even when only higher layers compile it;
  * CMake's target link graph (`cmake --graphviz`, written by check_layout.sh) and the
    target of every object, so a library that links a host-only or backend library is
    found even when nothing includes its headers.
"""
import collections
import json
import os
import re
import shlex
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

CXX_SUFFIXES = (".c", ".cc", ".cpp", ".cxx", ".h", ".hh", ".hpp", ".hxx", ".inl", ".ipp")


class Layers:
    def __init__(self, path):
        self.layer_of = {}  # unit -> layer index
        self.layer_names = []
        self.backends = set()
        self.link_backends = set()
        self.above = set()
        for n, raw in enumerate(open(path, encoding="utf-8"), 1):
            line = raw.split("#", 1)[0].split()
            if not line:
                continue
            kind, rest = line[0], line[1:]
            if kind == "layer" and len(rest) >= 2:
                self.layer_names.append(rest[0])
                for u in rest[1:]:
                    self._add(u, len(self.layer_names) - 1, path, n)
            elif kind == "backend" and len(rest) >= 2:
                if rest[0] not in self.layer_names:
                    sys.exit(f"{path}:{n}: backend layer '{rest[0]}' is not declared above it")
                for u in rest[1:]:
                    self._add(u, self.layer_names.index(rest[0]), path, n)
                    self.backends.add(u)
            elif kind == "link-backends":
                self.link_backends.update(rest)
            elif kind == "above":
                for u in rest:
                    self._add(u, None, path, n)
                    self.above.add(u)
            else:
                sys.exit(f"{path}:{n}: cannot read '{raw.strip()}'")
        self.units = sorted(self.layer_of, key=len, reverse=True)

    def _add(self, unit, layer, path, n):
        if unit in self.layer_of:
            sys.exit(f"{path}:{n}: unit {unit} declared twice")
        self.layer_of[unit] = layer

    def unit(self, rel):
        for u in self.units:
            if rel == u or rel.startswith(u + "/"):
                return u
        return None

    def describe(self, u):
        if u in self.above:
            return f"{u} (host-only)"
        if u in self.backends:
            return f"{u} (HAL backend)"
        return f"{u} (layer {self.layer_names[self.layer_of[u]]})"


def run(cmd, cwd=None):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        sys.exit(f"{shlex.join(cmd)} failed:\n{r.stderr}")
    return r.stdout


def ninja_deps(build):
    """object (relative to build) -> (state, [dependency paths as ninja recorded them])"""
    out = run(["ninja", "-C", build, "-t", "deps"])
    deps, cur = {}, None
    for line in out.splitlines():
        m = re.match(r"^(\S.*): #deps \d+, deps mtime \d+ \((\w+)\)$", line)
        if m:
            cur = []
            deps[m.group(1)] = (m.group(2), cur)
        elif line.startswith("    ") and cur is not None:
            cur.append(line.strip())
    return deps


def compile_commands(build):
    """object (relative to build) -> (source, directory, argv)"""
    out = {}
    for e in json.load(open(os.path.join(build, "compile_commands.json"), encoding="utf-8")):
        argv = e["arguments"] if "arguments" in e else shlex.split(e["command"])
        obj = argv[argv.index("-o") + 1]
        d = e["directory"]
        rel = os.path.relpath(os.path.join(d, obj), build)
        out[rel] = (os.path.join(d, e["file"]), d, argv)
    return out


def target_of(obj):
    m = re.search(r"(?:^|/)CMakeFiles/([^/]+)\.dir/", obj)
    return m.group(1) if m else None


def include_tree(tu, header=None):
    """The preprocessor's include edges (parent, line, child) of a translation unit, or of
    one header compiled on its own with that unit's flags (-include it into an empty file)."""
    source, directory, argv = tu
    argv = list(argv)
    i = argv.index("-o")
    del argv[i:i + 2]
    argv = [a for a in argv if a != "-c"]
    if header is not None:
        argv = [a for a in argv if os.path.join(directory, a) != source]
        argv += ["-x", "c++", "-include", header, "/dev/null"]
    argv += ["-E", "-o", "-"]
    r = subprocess.run(argv, cwd=directory, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        sys.exit(f"preprocessing failed: {shlex.join(argv)}\n{r.stderr[-2000:]}")
    # Line markers: '# N "file" 1' enters file (included at the parent's next line), '2'
    # returns to it; every other output line advances the current file's line.
    edges, stack = [], []  # stack of [file, next line]
    for text in r.stdout.splitlines():
        m = re.match(r'^# (\d+) "(.*)"((?: \d)*)$', text)
        if not m:
            if stack:
                stack[-1][1] += 1
            continue
        n, name, flags = int(m.group(1)), m.group(2), m.group(3).split()
        if "1" in flags:
            if stack and not stack[-1][0].startswith("<"):
                edges.append((os.path.join(directory, stack[-1][0]), stack[-1][1],
                              os.path.join(directory, name)))
            stack.append([name, n])
        elif "2" in flags:
            while len(stack) > 1 and stack[-1][0] != name:
                stack.pop()
            stack[-1] = [name, n]
        elif stack:
            stack[-1] = [name, n]
        else:
            stack.append([name, n])
    return edges


def graphviz_links(dot):
    labels, links = {}, []
    for line in open(dot, encoding="utf-8"):
        m = re.match(r'\s*"(node\d+)" \[ label = "([^"]*)"', line)
        if m:
            labels[m.group(1)] = m.group(2)
            continue
        m = re.match(r'\s*"(node\d+)" -> "(node\d+)"', line)
        if m:
            links.append((m.group(1), m.group(2)))
    return [(labels[a], labels[b]) for a, b in links if a in labels and b in labels]


def main():
    src, build, layers_file, dot = (os.path.realpath(a) for a in sys.argv[1:5])
    layers = Layers(layers_file)
    problems = []

    def rel(path):
        p = os.path.realpath(path)
        if p == build or p.startswith(build + "/") or not p.startswith(src + "/"):
            return None  # system, third-party or generated in the build tree
        return os.path.relpath(p, src)

    unassigned = set()

    def unit_of(path):
        r = rel(path)
        if r is None:
            return None, None
        u = layers.unit(r)
        if u is None:
            unassigned.add(r)
        return r, u

    edges = collections.defaultdict(list)  # (unit, unit) -> evidence lines

    def edge(ua, ub, why):
        if ua is not None and ub is not None and ua != ub:
            edges[(ua, ub)].append(why)

    deps = ninja_deps(build)
    cc = compile_commands(build)

    # Objects of the layered code must have a current dependency record.
    checked_tus = []
    for obj, tu in sorted(cc.items()):
        r, u = unit_of(tu[0])
        if u is None or u in layers.above:
            continue
        checked_tus.append(obj)
        state = deps.get(obj, (None, None))[0]
        if state != "VALID":
            problems.append(f"{obj}: no current dependency record ({state or 'not built'}): "
                            f"build the tree before checking it")

    # 1. ninja's dependency log: each object's source -> every file it was compiled with.
    headers_seen = collections.defaultdict(list)  # layered file -> objects compiled with it
    for obj, (_, files) in deps.items():
        if not files:
            continue
        source = os.path.join(build, files[0])
        rs, us = unit_of(source)
        for f in files[1:]:
            rf, uf = unit_of(os.path.join(build, f))
            if uf is None:
                continue
            edge(us, uf, f"{rs} is compiled with {rf} (ninja -t deps of {obj})")
            if uf not in layers.above and obj in cc:
                headers_seen[rf].append(obj)

    # 2. The preprocessor's include tree: which file included which. A header included a
    # second time leaves no trace (#pragma once), so an include is seen only where a file is
    # first included; every layered translation unit and every layered header on its own
    # (with the flags of a unit that includes it) gives each file's own includes.
    jobs = int(os.environ.get("PARALLAX_JOBS", os.cpu_count() or 2))
    runs = [(cc[o], None) for o in checked_tus]
    runs += [(cc[objs[0]], os.path.join(src, h)) for h, objs in sorted(headers_seen.items())
             if not h.endswith((".c", ".cc", ".cpp", ".cxx"))]
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        trees = list(pool.map(lambda run: include_tree(*run), runs))
    for tree in trees:
        for parent, line, child in tree:
            rp, up = unit_of(parent)
            rc, uc = unit_of(child)
            edge(up, uc, f"{rp}:{line} includes {rc}")

    # 3. CMake's target links; a target belongs to the units of its sources (or, for
    # generated sources, of the folder that defines it).
    target_units = collections.defaultdict(set)
    for obj, tu in cc.items():
        t = target_of(obj)
        if t is None:
            continue
        r, u = unit_of(tu[0])
        if u is None and r is None:
            d = obj.split("/CMakeFiles/")[0] if "/CMakeFiles/" in obj else ""
            u = layers.unit(d) if d else None
        if u is not None:
            target_units[t].add(u)
    for a, b in graphviz_links(dot):
        for ua in target_units.get(a, ()):
            for ub in target_units.get(b, ()):
                if ua != ub:
                    edges[(ua, ub)].append(f"target {a} links {b} (cmake --graphviz)")

    for r in sorted(unassigned):
        if r.endswith(CXX_SUFFIXES):
            problems.append(f"{r}: in no unit of {os.path.relpath(layers_file, src)}")

    # The rules, edge by edge; the preprocessor's "X:line includes Y" is the most precise
    # evidence, so it is shown first.
    def rank(w):
        return 0 if " includes " in w else 1 if " is compiled with " in w else 2

    for key in edges:
        edges[key] = sorted(set(edges[key]), key=lambda w: (rank(w), w))
    for (ua, ub), why in sorted(edges.items()):
        links = [w for w in why if w.startswith("target ")]
        includes = [w for w in why if not w.startswith("target ")]
        if ua in layers.above:
            continue
        msg = None
        if ub in layers.above:
            msg = "uses host-only code"
        elif ub in layers.backends and ua not in layers.backends:
            if includes:
                msg = "includes a HAL backend (the firmware sees backends only through hal/board.hpp)"
            elif ua not in layers.link_backends:
                msg = "links a HAL backend (only " + ", ".join(sorted(layers.link_backends)) + " may)"
        elif layers.layer_of[ub] > layers.layer_of[ua]:
            msg = "is an upward dependency"
        if msg:
            shown = (includes + links)[:3]
            problems.append(f"{layers.describe(ua)} -> {layers.describe(ub)} {msg}:\n    "
                            + "\n    ".join(shown)
                            + (f"\n    ... and {len(why) - 3} more" if len(why) > 3 else ""))

    # No cycle between units (Tarjan's strongly connected components).
    graph = collections.defaultdict(set)
    for ua, ub in edges:
        if ua not in layers.above and ub not in layers.above:
            graph[ua].add(ub)
    index, low, on_stack, stack, sccs = {}, {}, set(), [], []

    def strong(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                sccs.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    for comp in sccs:
        lines = [f"{a} -> {b}: {edges[(a, b)][0]}" for a in comp for b in comp
                 if (a, b) in edges]
        problems.append("cycle between " + ", ".join(comp) + ":\n    " + "\n    ".join(lines))

    if problems:
        print(f"layout check failed ({len(problems)} problems):")
        for p in problems:
            print("- " + p)
        sys.exit(1)
    n_inc = sum(len(w) for w in edges.values())
    print(f"layout ok: {len(checked_tus)} translation units of the layered code, "
          f"{len(trees)} include trees, {len(deps)} dependency records, "
          f"{len(graphviz_links(dot))} target links, {len(edges)} unit edges ({n_inc} uses) "
          f"hold to {os.path.relpath(layers_file, src)}")


if __name__ == "__main__":
    main()
