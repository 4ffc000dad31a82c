#!/usr/bin/env python3
"""Independent of bapbench's metrics: DEF, max, p99 and RMS joint error of two `positions` CSVs,
over the root and the bones of nonzero length in the ASF (the joints DEF counts).
Usage: joint_error.py A.csv B.csv SKELETON.asf  -> one JSON object on stdout"""
import csv
import json
import math
import sys


def bone_lengths(asf):
    lengths, name, in_bones = {}, None, False
    for line in open(asf):
        t = line.split()
        if not t:
            continue
        if t[0].startswith(":"):
            in_bones = t[0] == ":bonedata"
        elif in_bones and t[0] == "name":
            name = t[1]
        elif in_bones and t[0] == "length" and name:
            lengths[name] = float(t[1])
    return lengths


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


head, a = read(sys.argv[1])
head_b, b = read(sys.argv[2])
assert head == head_b and len(a) == len(b)
lengths = bone_lengths(sys.argv[3])
joints = [head[c][: -len(".x_units")] for c in range(1, len(head), 3)]
kept = [j for j, name in enumerate(joints) if name == "root" or lengths.get(name, 0) > 0]
dists, where = [], []
for i, (ra, rb) in enumerate(zip(a, b)):
    for j in kept:
        c = 1 + 3 * j
        dists.append(math.dist(ra[c:c + 3], rb[c:c + 3]))
        where.append((int(ra[0]), joints[j]))
n = len(a)
top = max(range(len(dists)), key=lambda k: (dists[k], -k))
ordered = sorted(dists)
p99 = ordered[math.ceil(0.99 * len(ordered)) - 1]
print(json.dumps({"def_units": sum(dists) / n, "max_error_units": dists[top], "p99_units": p99,
                  "rms_units": math.sqrt(sum(d * d for d in dists) / len(dists)),
                  "max_frame": where[top][0], "max_joint": where[top][1]}))
