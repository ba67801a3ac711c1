#!/usr/bin/env python3
"""Proves that .ci/imports.py fails CI on an import the layer table does not allow: it passes
on the tree as it is, and fails on a scratch copy of src/ where one file of `model/` imports
`run/` (and on one where `plot/` imports `scene/`). Exit 1 if the checker misses either."""
import os, shutil, subprocess, sys, tempfile
here = os.path.dirname(os.path.abspath(__file__))
src = os.path.join(here, "..", "src")
check = [sys.executable, os.path.join(here, "imports.py")]

def run(root):
    r = subprocess.run(check + ["--src", root], capture_output=True, text=True)
    return r.returncode, r.stdout

code, out = run(src)
if code != 0:
    sys.exit(f"imports.py fails on the tree itself:\n{out}")
failures = []
for rel, line in [("model/grid.rs", "use crate::run::Setup;"), ("plot/mod.rs", "use crate::scene::Scene;")]:
    with tempfile.TemporaryDirectory() as tmp:
        root = os.path.join(tmp, "src")
        shutil.copytree(src, root)
        path = os.path.join(root, rel)
        # first in the file: the checker ignores what follows `#[cfg(test)]`
        text = open(path, encoding="utf-8").read()
        with open(path, "w", encoding="utf-8") as f:
            f.write(f"{line}\n{text}")
        code, out = run(root)
        if code == 0 or "not allowed" not in out:
            failures.append(f"{rel} + `{line}`: exit {code}, output:\n{out}")
        else:
            print(f"ok: {rel} + `{line}` refused: {out.strip().splitlines()[0]}")
if failures:
    sys.exit("imports.py accepted a disallowed import:\n" + "\n".join(failures))
