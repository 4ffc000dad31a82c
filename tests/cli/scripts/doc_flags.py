#!/usr/bin/env python3
"""Every flag the README and docs/ show on a bapbench command line is one that command takes, and the
motion flags the README names run on a small clip in every command that reads a motion.
Usage: doc_flags.py BAPBENCH SOURCE_DIR SCRATCH_DIR   (exit 1 naming each failure)"""
import pathlib
import re
import subprocess
import sys

bapbench, src, scratch = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
failures = []


def run(args, cwd=scratch):
    return subprocess.run([bapbench] + args, capture_output=True, text=True, cwd=cwd)


commands = set(re.findall(r"^  ([a-z][a-z-]+)\s", run(["--help"]).stdout, re.M))
assert {"tables", "frontier", "encode", "decode", "info"} <= commands, commands

# Command lines in prose, code blocks and the README's command table.
pairs = {}
docs = [src / "README.md"] + sorted((src / "docs").rglob("*.md"))
for doc in docs:
    for line in doc.read_text().splitlines():
        for m in re.finditer(r"(?:bapbench|^\| `)\s*([a-z][a-z-]*)\b([^|`\n]*)", line):
            cmd, rest = m.group(1), m.group(2)
            if cmd not in commands:
                continue
            for flag in re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", rest):
                pairs.setdefault((cmd, flag), set()).add(doc.relative_to(src).as_posix())
if len(pairs) < 30:
    failures.append(f"only {len(pairs)} command-line flags found in the docs: the reader is broken")
helps = {}
for (cmd, flag), where in sorted(pairs.items()):
    helps.setdefault(cmd, run([cmd, "--help"]).stdout)
    if not re.search(r"(?<![\w-])" + re.escape(flag) + r"(?![\w-])", helps[cmd]):
        failures.append(f"{', '.join(sorted(where))}: `bapbench {cmd} {flag}`, but {cmd} takes no {flag}")

# "Every command that reads a motion takes --asf, --source-fps, --fps, --frames, --levels and, for BVH,
# --length-unit": each one alone, on a small clip.
readme = (src / "README.md").read_text()
sentence = re.search(r"takes\s+`--asf`.*?--length-unit", readme, re.S)
if not sentence:
    failures.append("README.md: the motion-flags sentence is gone")
data = src / "data"
amc, asf, bvh = str(data / "02_03.amc"), str(data / "02.asf"), str(data / "131_01.bvh")
flags = {"--asf": [amc, "--asf", asf], "--source-fps": [amc, "--source-fps", "60"], "--fps": [amc, "--fps", "33"],
         "--frames": [amc, "--frames", "1:40"], "--levels": [amc, "--levels", "depth"],
         "--length-unit": [bvh, "--length-unit", "cm", "--frames", "1:40"]}
for flag in re.findall(r"--[a-z-]+", sentence.group(0) if sentence else ""):
    if flag not in flags:
        failures.append(f"README.md names the motion flag {flag}, which this test does not know")
per_command = {"info": [], "positions": ["-o", "p.csv"], "encode": ["--codec", "zfp", "-o", "x.zfp"],
               "search": ["--f", "0.4", "--nd-step", "64", "--progress", "never"]}
for cmd, extra in per_command.items():
    for flag, args in flags.items():
        a = [cmd] + args + (["--frames", "1:40"] if cmd == "search" and flag != "--frames" and "--frames" not in args else [])
        r = run(a + extra)
        if r.returncode != 0:
            failures.append(f"bapbench {' '.join(a + extra)}: exit {r.returncode}: {r.stderr.strip()}")
# tables and frontier: every motion flag at once (AMC clips; --length-unit is for BVH corpora).
quick = ["--no-native", "--clips", "jog", "--min-reps", "1", "--min-time", "0", "--meters", "none", "--progress", "never"]
motion = ["--asf", asf, "--source-fps", "120", "--frames", "1:40", "--levels", "depth"]
for cmd, extra in {"tables": quick + ["--no-frontier", "--max-nd-values", "3", "--search-reps", "1", "--fps", "33"],
                   "frontier": ["--clips", "jog", "--codecs", "zfp:tolerance=8", "--meters", "none", "--progress", "never",
                                "--fps", "33"]}.items():
    r = run([cmd] + extra + motion + ["--out", f"{cmd}-out"])
    if r.returncode != 0:
        failures.append(f"bapbench {cmd} {' '.join(motion)}: exit {r.returncode}: {r.stderr.strip()}")
for f in failures:
    print(f)
sys.exit(1 if failures else 0)
