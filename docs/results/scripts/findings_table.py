#!/usr/bin/env python3
"""Print the findings of an `rbcflow report` (its report.json) as a Markdown table.

Usage: findings_table.py REPORT.json

One row per finding: its study, its id, the paper's claim, the numbers that decide it and the
verdict (pass, fail, within spread, not run), study by study, then the counts.
"""
import json
import sys


def cell(text):
    # A Markdown table cell: pipes escaped, one line.
    return str(text).replace("|", "\\|").replace("\n", " ")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        report = json.load(f)
    print("| study | finding | the paper | numbers | verdict |")
    print("|---|---|---|---|---|")
    for study in report["studies"]:
        for finding in study["findings"]:
            verdict = finding["verdict"].replace("_", " ")
            if verdict in ("fail", "within spread"):
                verdict = f"**{verdict}**"
            print(f"| {cell(study['name'])} | {cell(finding['id'])} | {cell(finding['claim'])} | {cell(finding['numbers'])} | {verdict} |")
    print()
    print(f"{report['pass']} pass, {report['fail']} fail, {report['within_spread']} within spread, "
          f"{report['not_run']} not run.")


if __name__ == "__main__":
    main()
