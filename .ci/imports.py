#!/usr/bin/env python3
"""Module import graph of levee's src/ from `crate::` and `super::` paths, checked against the
layer table of ARCHITECTURE.md (its "may import" column): prints every import between layers
that the table does not allow, and every cycle between files and between layers. Exit 1 if
there is any. Usage: .ci/imports.py [--layers] [-v] [--src DIR] [--table FILE]"""
import os, re, sys
here = os.path.dirname(os.path.abspath(__file__))
def arg(flag, default):
    return sys.argv[sys.argv.index(flag) + 1] if flag in sys.argv else default
root = arg("--src", os.path.join(here, "..", "src"))
table = arg("--table", os.path.join(here, "..", "ARCHITECTURE.md"))
files = {}
for d, _, fs in os.walk(root):
    for f in fs:
        if f.endswith(".rs"):
            p = os.path.relpath(os.path.join(d, f), root)
            m = p[:-3].replace(os.sep, "::")
            m = re.sub(r"(::)?mod$", "", m)
            if m in ("lib", "main"):
                continue
            files[m] = open(os.path.join(d, f)).read()
mods = set(files)
def resolve(path):
    parts = path.split("::")
    for k in range(len(parts), 0, -1):
        c = "::".join(parts[:k])
        if c in mods:
            return c
    return None
edges = {m: set() for m in mods}
for m, text in files.items():
    # strip #[cfg(test)] mod tests: tests may reach anywhere below
    i = text.find("#[cfg(test)]")
    body = text if i < 0 else text[:i]
    body = re.sub(r"//[^\n]*", "", body)
    for g in re.finditer(r"crate::([A-Za-z_][A-Za-z0-9_]*(?:::[A-Za-z_][A-Za-z0-9_]*)*)", body):
        t = resolve(g.group(1))
        if t and t != m:
            edges[m].add(t)
    # relative paths to child modules (`report::x` inside validation/mod.rs)
    for c in mods:
        direct = c.count("::") == (m.count("::") + 1 if m else 0)
        if direct and (c.startswith(m + "::") or not m):
            name = c.rsplit("::", 1)[-1]
            if re.search(r"(?<![:\w])(self::)?" + name + r"::", body):
                edges[m].add(c)
    for g in re.finditer(r"\bsuper::\{([^}]*)\}", body):
        parent = m.rsplit("::", 1)[0] if "::" in m else ""
        for name in re.findall(r"[A-Za-z_][A-Za-z0-9_]*", g.group(1)):
            t = resolve((parent + "::" if parent else "") + name) or parent
            if t and t != m:
                edges[m].add(t)
    for g in re.finditer(r"\bsuper::([A-Za-z_][A-Za-z0-9_]*)", body):
        parent = m.rsplit("::", 1)[0] if "::" in m else ""
        t = resolve((parent + "::" if parent else "") + g.group(1))
        if t and t != m:
            edges[m].add(t)
def cycles(g):
    idx, low, st, on, out, n = {}, {}, [], set(), [], [0]
    def sc(v):
        idx[v] = low[v] = n[0]; n[0] += 1; st.append(v); on.add(v)
        for w in g[v]:
            if w not in idx: sc(w); low[v] = min(low[v], low[w])
            elif w in on: low[v] = min(low[v], idx[w])
        if low[v] == idx[v]:
            c = []
            while True:
                w = st.pop(); on.discard(w); c.append(w)
                if w == v: break
            if len(c) > 1: out.append(sorted(c))
    for v in sorted(g):
        if v not in idx: sc(v)
    return out
bad = cycles(edges)
layer = lambda m: m.split("::")[0]
lg = {}
for m, ts in edges.items():
    lg.setdefault(layer(m), set())
    for t in ts:
        if layer(t) != layer(m): lg[layer(m)].add(layer(t))
lbad = cycles(lg)
if "--layers" in sys.argv or "-v" in sys.argv:
    for l in sorted(lg): print(f"{l:12} -> {', '.join(sorted(lg[l]))}")
if "-v" in sys.argv:
    for m in sorted(edges): print(f"  {m:30} -> {', '.join(sorted(edges[m]))}")
# the table: rows "| `layer/` | owns | may import |", the last cell's backticked names
allowed = {}
for line in open(table, encoding="utf-8"):
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    m = re.fullmatch(r"`([a-z_]+)/`", cells[0]) if len(cells) == 3 else None
    if m:
        allowed[m.group(1)] = set(re.findall(r"`([a-z_]+)`", cells[2]))
denied = []
for m in sorted(edges):
    if layer(m) not in allowed:
        denied.append(f"{m}: layer `{layer(m)}/` has no row in {os.path.basename(table)}")
        continue
    for t in sorted(edges[m]):
        if layer(t) != layer(m) and layer(t) not in allowed[layer(m)]:
            denied.append(f"{m} imports {t}: `{layer(m)}/` may import only "
                          + (", ".join(sorted(allowed[layer(m)])) or "nothing of levee"))
for d in denied: print("not allowed:", d)
for c in bad: print("file cycle:", " <-> ".join(c))
for c in lbad: print("layer cycle:", " <-> ".join(c))
sys.exit(1 if bad or lbad or denied else 0)
