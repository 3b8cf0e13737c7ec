#!/usr/bin/env python3
"""Tests that cannot quietly vanish: compares a CTest run's JUnit report with a committed list.

  check_tests.py JUNIT.xml EXPECTED.txt ALLOWLIST.txt [--write]

Fails (exit 1) when a test named in EXPECTED.txt did not run (missing from the report: a tool
went missing, a target was dropped), or when a test was skipped that ALLOWLIST.txt does not name
(the CUDA tests, which skip without a GPU and run on the GPU machine). New tests are reported,
not failed: add them with --write. Lines starting with '#' are comments.
"""
import sys
import xml.etree.ElementTree as ET


def normal(name):
    """The name without GoogleTest's value printout ("  # GetParam() = 40-byte object <...>"),
    which holds raw bytes (pointers among them) that change from run to run."""
    return name.split("  # ")[0].strip()


def names(path):
    with open(path, encoding="utf-8") as f:
        return {normal(line) for line in f if line.strip() and not line.startswith("#")}


def main():
    args = [a for a in sys.argv[1:] if a != "--write"]
    if len(args) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    junit, expected_path, allow_path = args
    try:
        root = ET.parse(junit).getroot()
    except (OSError, ET.ParseError) as e:
        print(f"check_tests: {junit}: {e}", file=sys.stderr)
        return 2
    ran, skipped = set(), set()
    for case in root.iter("testcase"):
        name = normal(case.get("name", ""))
        ran.add(name)
        if case.find("skipped") is not None or case.get("status") in ("notrun", "disabled"):
            skipped.add(name)
    if "--write" in sys.argv:
        with open(expected_path, "w", encoding="utf-8") as f:
            f.write("# Every test this suite must run (scripts/check_tests.py --write regenerates it).\n")
            f.writelines(n + "\n" for n in sorted(ran))
        print(f"check_tests: wrote {len(ran)} names to {expected_path}")
        return 0
    expected, allowed = names(expected_path), names(allow_path)
    missing = sorted(expected - ran)
    bad_skips = sorted(skipped - allowed)
    new = sorted(ran - expected)
    for n in missing:
        print(f"check_tests: MISSING (expected by {expected_path}): {n}")
    for n in bad_skips:
        print(f"check_tests: SKIPPED but not in {allow_path}: {n}")
    if new:
        print(f"check_tests: {len(new)} new test(s) not in {expected_path} (add them with --write): "
              + ", ".join(new[:5]) + (" ..." if len(new) > 5 else ""))
    print(f"check_tests: {len(ran)} ran, {len(skipped)} skipped (allowed), {len(missing)} missing, "
          f"{len(bad_skips)} skipped without reason")
    return 1 if missing or bad_skips else 0


if __name__ == "__main__":
    sys.exit(main())
