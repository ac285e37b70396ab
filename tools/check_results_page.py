#!/usr/bin/env python3
"""Keeps docs/results.md true: every table on the page that claims measured numbers must be what
`neuromod report` computes from the committed run outputs under results/.

A checked table sits between two HTML comments:

    <!-- check: results/<experiment> [report options...] -->
    | method | ... |
    |---|---|
    | npn | 0.93 ± 0.29 | ... |
    <!-- end check -->

For each block the checker copies results/<experiment> to a temporary directory (report writes
report.md and plots into the run directory), runs `neuromod report --no-plots [options] COPY`,
and requires every table row of the block to appear, verbatim, as a line of the report's output.
A number on the page that no committed run supports, a missing results folder, or an empty block
fails. `--self-test` also checks that editing one digit of a checked row is caught.

Usage: check_results_page.py --neuromod PATH --root REPO [--page docs/results.md] [--self-test]
"""
import argparse
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

BLOCK = re.compile(r"<!-- check: (?P<args>[^>]*?) -->\n(?P<body>.*?)<!-- end check -->", re.S)


def table_rows(body):
    rows = []
    for line in body.splitlines():
        line = line.strip()
        if not line.startswith("|"):
            continue
        if re.fullmatch(r"\|[\s:|-]*\|", line):  # the header separator
            continue
        rows.append(line)
    return rows


def report_lines(neuromod, root, args, cache):
    key = " ".join(args)
    if key in cache:
        return cache[key]
    source = root / args[0]
    # A finished run writes */seed*/summary.json (penna-compare: */seed*/compare.json).
    if not (source.is_dir() and (any(source.glob("*/seed*/summary.json")) or
                                 any(source.glob("*/seed*/compare.json")))):
        raise SystemExit(f"results page: '{args[0]}' has no committed run "
                         "(no */seed*/summary.json or compare.json)")
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / source.name
        shutil.copytree(source, copy)
        out = subprocess.run([neuromod, "report", "--no-plots", *args[1:], str(copy)],
                             capture_output=True, text=True, check=False)
        if out.returncode != 0:
            raise SystemExit(f"results page: `neuromod report {key}` failed:\n{out.stderr}")
    lines = {line.strip() for line in out.stdout.splitlines()}
    cache[key] = lines
    return lines


def check(page_text, neuromod, root):
    problems = []
    cache = {}
    blocks = list(BLOCK.finditer(page_text))
    if not blocks:
        problems.append("no checked tables on the page")
    for block in blocks:
        args = shlex.split(block.group("args"))
        rows = table_rows(block.group("body"))
        if not args:
            problems.append("a check block names no results folder")
            continue
        if not rows:
            problems.append(f"check block for {args[0]} has no table rows")
            continue
        lines = report_lines(neuromod, root, args, cache)
        for row in rows:
            if row not in lines:
                problems.append(f"{args[0]}: row not produced by the committed runs: {row}")
    return problems, len(blocks)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--neuromod", required=True)
    parser.add_argument("--root", required=True, type=Path)
    parser.add_argument("--page", default="docs/results.md")
    parser.add_argument("--self-test", action="store_true")
    a = parser.parse_args()
    text = (a.root / a.page).read_text(encoding="utf-8")
    problems, blocks = check(text, a.neuromod, a.root)
    for p in problems:
        print("FAIL", p)
    if problems:
        print(f"0 passed, {len(problems)} failed")
        return 1
    if a.self_test:
        # Edit one digit inside the first checked row: the check must catch it.
        block = next(BLOCK.finditer(text))
        row = table_rows(block.group("body"))[-1]
        m = re.search(r"\d", row.split("|", 2)[2])
        if m is None:
            print("FAIL self-test: the checked row has no digit to edit")
            return 1
        at = len(row.split("|", 2)[0]) + len(row.split("|", 2)[1]) + 2 + m.start()
        edited_row = row[:at] + str((int(row[at]) + 1) % 10) + row[at + 1:]
        edited = text.replace(row, edited_row, 1)
        edited_problems, _ = check(edited, a.neuromod, a.root)
        if not edited_problems:
            print("FAIL self-test: an edited number was not caught")
            return 1
    print(f"{blocks} passed, 0 failed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
