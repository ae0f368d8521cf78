#!/usr/bin/env python3
"""Prints the criterion medians of the linalg-bench run as a Markdown table.

Usage: python3 medians.py [CRITERION_DIR ...]   (default: $CARGO_TARGET_DIR/criterion, else
target/criterion beside this file). With several directories (copies of criterion/ saved after
each run) every cell is the minimum of that benchmark's medians over the runs, the estimate
least inflated by other processes on a shared machine. Groups ending in `@cpu` are the
LINALG_BENCH_CLOCK=cpu run and get their own table.
"""
import json
import os
import sys

COLUMNS = ["hand_rolled", "nalgebra_fixed", "nalgebra_dyn", "faer", "faer_inplace", "faer_par2"]


def fmt(ns):
    if ns is None:
        return "-"
    if ns < 1000:
        return f"{ns:.0f} ns"
    if ns < 1e6:
        return f"{ns / 1e3:.2f} us"
    return f"{ns / 1e6:.2f} ms"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default = os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(here, "target")), "criterion")
    roots = sys.argv[1:] or [default]
    tables = {}
    for root in roots:
        collect(root, tables)
    emit(tables)


def collect(root, tables):
    for dirpath, _, files in os.walk(root):
        if not dirpath.endswith(os.sep + "new") or "estimates.json" not in files:
            continue
        with open(os.path.join(dirpath, "benchmark.json")) as f:
            bench = json.load(f)
        with open(os.path.join(dirpath, "estimates.json")) as f:
            median = json.load(f)["median"]["point_estimate"]
        group = bench["group_id"]
        clock = "cpu" if group.endswith("@cpu") else "wall"
        group = group.removesuffix("@cpu")
        shape = bench.get("value_str") or ""
        cell = tables.setdefault(clock, {}).setdefault((group, shape), {})
        fid = bench["function_id"]
        cell[fid] = min(cell.get(fid, median), median)


def emit(tables):
    for clock in ("wall", "cpu"):
        if clock not in tables:
            continue
        rows = tables[clock]
        cols = [c for c in COLUMNS if any(c in r for r in rows.values())]
        print(f"\n{clock} clock: median per call\n")
        print("| kernel | n | " + " | ".join(cols) + " | best faer / best nalgebra |")
        print("|---|---|" + "---|" * len(cols) + "---|")

        def key(k):
            g, s = k
            return (g, int(s) if s.isdigit() else 0)

        for (group, shape) in sorted(rows, key=key):
            r = rows[(group, shape)]
            na = [r[c] for c in ("nalgebra_fixed", "nalgebra_dyn") if c in r]
            fa = [r[c] for c in ("faer", "faer_inplace", "faer_par2") if c in r]
            ratio = f"{min(fa) / min(na):.2f}" if na and fa else "-"
            print(f"| {group} | {shape} | " + " | ".join(fmt(r.get(c)) for c in cols) + f" | {ratio} |")


if __name__ == "__main__":
    main()
