#!/usr/bin/env python3
"""Checks that every test docs/robustness.md cites in its "Bad input and faults" table exists.

A cell names a test binary (`test_x`, `fuzz_x`, `fuzz_replay_x`) and then `Suite.Test`
names (`.Test` reuses the last suite; `*` in a name is a wildcard). Binaries
must be CMake targets under tests/, tests must be TEST/TEST_F/TEST_P in tests/. Exit 1 and
one line per missing name otherwise.  Usage: python3 tools/check-robustness-tests.py
"""
import fnmatch
import glob
import os
import re
import sys

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
os.chdir(root)
doc = open("docs/robustness.md", encoding="utf-8").read()
table = doc.split("## Bad input and faults", 1)[1].split("\n## ", 1)[0]

tests = set()
for path in glob.glob("tests/**/*.cpp", recursive=True):
    text = open(path, encoding="utf-8", errors="replace").read()
    for m in re.finditer(r"\bTEST(?:_F|_P)?\(\s*(\w+)\s*,\s*(\w+)\s*\)", text):
        tests.add((m.group(1), m.group(2)))
cmake = "".join(open(p, encoding="utf-8").read()
                for p in glob.glob("tests/**/CMakeLists.txt", recursive=True))

missing = []
cited = 0
for line in table.splitlines():
    if not line.startswith("|") or line.startswith("|---"):
        continue
    cells = line.split("|")
    if len(cells) < 5 or cells[1].strip() == "bad input / fault":
        continue
    suite = None
    for tok in re.findall(r"`([^`]+)`", cells[-2]):
        if re.fullmatch(r"(test|fuzz)_\w+", tok):
            target = re.sub(r"^fuzz_(replay_)?", "", tok)
            if not (re.search(r"\b" + re.escape(tok) + r"\b", cmake) or
                    re.search(r"myoface_add_fuzzer\(\s*" + re.escape(target) + r"\b", cmake)):
                missing.append("binary " + tok)
            continue
        m = re.fullmatch(r"((?:[A-Z]\w*)?)\.([A-Z*][\w*]*)", tok)  # Suite.Test, .Test
        if not m:
            continue  # fuzz_*_decoder, corpus paths, option names
        if m.group(1):
            suite = m.group(1)
        if suite is None:
            missing.append("test " + tok + " (no suite before it)")
            continue
        cited += 1
        name = m.group(2)
        if "*" in name:
            ok = any(s == suite and fnmatch.fnmatchcase(t, name) for s, t in tests)
        else:
            ok = (suite, name) in tests
        if not ok:
            missing.append("test %s.%s" % (suite, name))

for m in missing:
    print("docs/robustness.md cites a missing " + m)
print("%d test names checked, %d missing" % (cited, len(missing)))
sys.exit(1 if missing else 0)
