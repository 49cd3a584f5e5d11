#!/usr/bin/env python3
"""Runs the command blocks of README.md's "The `rtls` command" section as written (issue 19: the
README's commands must run from a fresh clone), with $O pointed at a scratch folder, and checks that
they leave nothing in the checkout. `rtls serve` lines are skipped (they do not end by themselves).
  /usr/bin/python3 tools/check_readme.py --root . --out build/test-scratch/readme [--rtls build/bin/rtls]
Exit 0 when every command succeeded; otherwise the failing command and its output."""
import argparse
import os
import shutil
import subprocess
import sys


def blocks(readme):
    text = open(readme).read()
    start = text.index("## The `rtls` command")
    end = text.index("\n## ", start + 1)
    section, out, pos = text[start:end], [], 0
    while True:
        a = section.find("```sh\n", pos)
        if a < 0:
            return out
        b = section.index("```", a + 6)
        out.append(section[a + 6:b])
        pos = b + 3


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=".")
    ap.add_argument("--out", required=True)
    ap.add_argument("--rtls", default="build/bin/rtls", help="the binary the README calls build/bin/rtls")
    a = ap.parse_args()
    root = os.path.abspath(a.root)
    out = os.path.abspath(a.out)
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    lines = []
    for b in blocks(os.path.join(root, "README.md")):
        for line in b.splitlines():
            if line.startswith("O="):  # the README's output folder, here a scratch one
                line = f"O={out}; mkdir -p $O"
            if "rtls serve" in line:
                continue
            lines.append(line.replace("build/bin/rtls", os.path.abspath(a.rtls)))
    if not any(l.startswith("O=") for l in lines):
        sys.exit("README: no O=... line: the commands would write into the checkout")
    before = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=root,
                            capture_output=True, text=True).stdout
    script = "set -e\nset -x\n" + "\n".join(lines) + "\n"
    r = subprocess.run(["bash", "-c", script], cwd=root, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"a README command failed ({r.returncode}):\n{r.stderr[-4000:]}")
    after = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=root,
                           capture_output=True, text=True).stdout
    if after != before:
        new = sorted(set(after.splitlines()) - set(before.splitlines()))
        sys.exit("README commands wrote into the checkout:\n" + "\n".join(new))
    print(f"check_readme: {sum(1 for l in lines if os.path.abspath(a.rtls) in l)} commands ran")


if __name__ == "__main__":
    main()
