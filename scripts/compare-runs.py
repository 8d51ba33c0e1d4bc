#!/usr/bin/env python3
"""Compares two finished runs of the same lighting cases, for instance
results/quick (400x300) and results/paper-subset (800x600): per case, the
primary N(t)'s decisive-pair agreement and Spearman from validation.csv, the
winner by m_N (table1.csv) and by bad1 (ground_truth.csv), and the Spearman
rank correlation of the matchers' m_N and bad1 between the two runs.
Prints a Markdown table (the README's resolution comparison).

    python3 scripts/compare-runs.py results/quick results/paper-subset
"""
import csv
import os
import sys


def read_csv(run, name):
    path = os.path.join(run, name)
    if not os.path.exists(path):
        sys.exit(f"error: {path} not found (is {run} a finished run with ground truth?)")
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def validation(run):
    return {r["case"]: r for r in read_csv(run, "validation.csv") if r.get("metric") == "primary"}


def by_case(rows, column):
    out = {}
    for r in rows:
        try:
            out.setdefault(r["case"], {})[r["matcher"]] = float(r[column])
        except (KeyError, ValueError):
            pass  # a matcher without a value (not run, no ground truth)
    return out


def spearman(a, b):
    """Spearman's rho over the keys both have (values are distinct floats)."""
    keys = sorted(set(a) & set(b))
    if len(keys) < 2:
        return float("nan")

    def ranks(v):
        return {k: i for i, k in enumerate(sorted(keys, key=lambda k: v[k]))}

    ra, rb, n = ranks(a), ranks(b), len(keys)
    return 1 - 6 * sum((ra[k] - rb[k]) ** 2 for k in keys) / (n * (n * n - 1))


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: compare-runs.py RUN_A RUN_B")
    a, b = sys.argv[1:]
    va, vb = validation(a), validation(b)
    ta, tb = by_case(read_csv(a, "table1.csv"), "m_N"), by_case(read_csv(b, "table1.csv"), "m_N")
    ga = by_case(read_csv(a, "ground_truth.csv"), "bad1_nonocc")
    gb = by_case(read_csv(b, "ground_truth.csv"), "bad1_nonocc")
    print(f"| case | decisive / Spearman, {a} | decisive / Spearman, {b} | best by m_N | "
          "best by bad1 | rank corr. of m_N | of bad1 |")
    print("|---|---|---|---|---|---:|---:|")
    for case in [c for c in va if c in vb and c in ta and c in tb]:
        agree = lambda v: "%.2f / %.2f" % (float(v["decisive_agreement"]), float(v["spearman"]))
        best_n = lambda t: max(t[case], key=t[case].get)
        best_g = lambda g: min(g[case], key=g[case].get) if case in g else "-"
        neg = lambda g: {k: -v for k, v in g.get(case, {}).items()}
        print("| %s | %s | %s | %s / %s | %s / %s | %.2f | %.2f |" % (
            case, agree(va[case]), agree(vb[case]), best_n(ta), best_n(tb), best_g(ga),
            best_g(gb), spearman(ta[case], tb[case]), spearman(neg(ga), neg(gb))))


if __name__ == "__main__":
    main()
