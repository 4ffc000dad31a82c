#!/usr/bin/env python3
"""Recomputes a merged frontier's corpus totals from its frontier.csv, the per-trial rows, and compares
them with corpus.csv: a second implementation of the definitions in reports/corpus_totals.h, written
apart from it (Python; percentiles by linear interpolation between order statistics, numpy's default
method, spelled out here), so that the test does not trust the code it checks.
Usage: check_totals.py MERGED_DIR TRIALS   (TRIALS: how many trials each rate must have)"""
import csv
import math
import sys


TARGETS = [0.01, 0.05, 0.1, 0.5, 1.0]
REF = "mpeg4-fast"
METRICS = {"joints": ("max_error_cm", "p99_cm", "mean_error_cm", "samples_joints"),
           "vp3cm": ("vp_max_error_cm", "vp_p99_cm", "vp_mean_cm", "vp_samples_n")}


def fail(msg):
    print("check_totals: " + msg, file=sys.stderr)
    sys.exit(1)


def close(a, b, what, rel=2e-5):
    if not math.isclose(a, b, rel_tol=rel, abs_tol=1e-9):
        fail(f"{what}: corpus.csv has {b}, recomputed {a}")


def percentile(values, q):
    v = sorted(values)
    pos = (len(v) - 1) * q / 100
    lo = math.floor(pos)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (pos - lo) * (v[hi] - v[lo])


def num(s):
    return float(s) if s != "" else None


def main():
    d, trials_expected = sys.argv[1], int(sys.argv[2])
    pts = list(csv.DictReader(open(f"{d}/frontier.csv", newline="")))
    rows = list(csv.DictReader(open(f"{d}/corpus.csv", newline="")))
    if not pts:
        fail("frontier.csv has no points")
    for p in pts:
        p["fps_v"] = float(p["fps"])
        p["bytes_v"] = int(p["bytes"])
        p["samples_joints"] = str(int(p["frames"]) * int(p["error_joints_n"]))
        # A clip's float32 size: frames × dofs × 4, so a whole number of 4-byte rows.
        if int(p["raw_float_bytes"]) % (4 * int(p["frames"])) != 0:
            fail(f"{p['clip']}: raw_float_bytes {p['raw_float_bytes']} is not frames × dofs × 4")
    rates = sorted({p["fps_v"] for p in pts})
    codecs = sorted({p["codec"] for p in pts})
    got = {(float(r["fps"]), r["error_metric"], r["codec"], float(r["target_max_error_cm"])): r for r in rows}
    want_keys = {(f, m, c, t) for f in rates for m in METRICS for c in codecs for t in TARGETS}
    if set(got) != want_keys:
        fail(f"corpus.csv rows {sorted(set(got) ^ want_keys)[:4]}... differ from rates × metrics × codecs × targets")
    checked = 0
    for fps in rates:
        clips = sorted({p["clip"] for p in pts if p["fps_v"] == fps})
        if len(clips) != trials_expected:
            fail(f"{fps} fps: {len(clips)} trials, expected {trials_expected}")
        for metric, (emax, ep99, emean, esamples) in METRICS.items():
            def best(codec, clip, target):
                ok = [p for p in pts if p["fps_v"] == fps and p["codec"] == codec and p["clip"] == clip
                      and float(p[emax]) <= target]
                return min(ok, key=lambda p: (p["bytes_v"], float(p[emax]), p["settings"])) if ok else None
            for codec in codecs:
                for target in TARGETS:
                    r = got[(fps, metric, codec, target)]
                    what = f"{fps:g} fps {metric} {codec} {target:g} cm"
                    chosen = [b for b in (best(codec, c, target) for c in clips) if b is not None]
                    if int(r["trials"]) != len(clips) or int(r["trials_met"]) != len(chosen):
                        fail(f"{what}: trials {r['trials']}/{r['trials_met']}, recomputed {len(clips)}/{len(chosen)}")
                    rel = []
                    for c in clips:
                        a, ref = best(codec, c, target), best(REF, c, target)
                        if a is not None and ref is not None:
                            rel.append(a["bytes_v"] / ref["bytes_v"])
                    if int(r["relative_trials"]) != len(rel):
                        fail(f"{what}: relative_trials {r['relative_trials']}, recomputed {len(rel)}")
                    for q, col in ((10, "p10"), (50, "median"), (90, "p90")):
                        v = num(r[f"bytes_vs_{REF}_{col}"])
                        if rel:
                            close(percentile(rel, q), v if v is not None else float("nan"), f"{what} {col}")
                        elif v is not None:
                            fail(f"{what}: a {col} without trials")
                    if len(chosen) < len(clips):
                        if r["bytes"] != "":
                            fail(f"{what}: totals over part of the corpus")
                        continue
                    raw = sum(int(p["raw_float_bytes"]) for p in chosen)
                    byt = sum(p["bytes_v"] for p in chosen)
                    n = [float(p[esamples]) for p in chosen]
                    if int(r["raw_float_bytes"]) != raw or int(r["bytes"]) != byt:
                        fail(f"{what}: bytes {r['raw_float_bytes']}/{r['bytes']}, recomputed {raw}/{byt}")
                    if int(r["frames"]) != sum(int(p["frames"]) for p in chosen):
                        fail(f"{what}: frames {r['frames']}")
                    close(raw / byt, float(r["ratio"]), f"{what} ratio")
                    mx = max(float(p[emax]) for p in chosen)
                    if mx > target:
                        fail(f"{what}: max error {mx} above the target")
                    close(mx, float(r["max_error_cm"]), f"{what} max")
                    close(max(float(p[ep99]) for p in chosen), float(r["p99_cm_max_over_trials"]), f"{what} p99 max")
                    close(sum(float(p[ep99]) * w for p, w in zip(chosen, n)) / sum(n), float(r["p99_cm_weighted_mean"]), f"{what} p99 w")
                    close(sum(float(p[emean]) * w for p, w in zip(chosen, n)) / sum(n), float(r["mean_error_cm"]), f"{what} mean")
                    fr = [int(p["frames"]) for p in chosen]
                    dec = [num(p["decode_cpu_ns_per_frame"]) for p in chosen]
                    if all(v is not None for v in dec):
                        close(sum(v * f for v, f in zip(dec, fr)) / sum(fr), float(r["decode_cpu_ns_per_frame"]), f"{what} decode")
                    smp = [num(p["sample_ns_per_pose"]) for p in chosen]
                    if all(not p["sample_cost"].startswith("O(n)") for p in chosen) and all(v is not None for v in smp):
                        close(sum(smp) / len(smp), float(r["sample_ns_per_pose"]), f"{what} sample")
                    elif r["sample_ns_per_pose"] != "":
                        fail(f"{what}: sample ns for a codec that decodes whole streams per pose")
                    close(sum(float(p["encode_ms"]) for p in chosen) / 1e3, float(r["encode_s"]), f"{what} encode")
                    checked += 1
    if checked == 0:
        fail("no complete total to check")
    print(f"check_totals: {len(rows)} rows of corpus.csv, {checked} complete totals, agree with {len(pts)} points")


main()
