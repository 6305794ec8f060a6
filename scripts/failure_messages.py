#!/usr/bin/env python3
"""Print each failed or erred test case of JUnit XML result files, one short block per case.

Usage: failure_messages.py SUITE_NAME RESULT.xml [RESULT.xml ...]
scripts/run_tests prints these last, so that the tail of a CI log names what failed and why.
"""
import sys
import xml.etree.ElementTree as ET

LIMIT = 1200  # characters of a message


def main(argv: list) -> int:
    suite, files = argv[1], argv[2:]
    for path in files:
        try:
            root = ET.parse(path).getroot()
        except (ET.ParseError, OSError) as err:
            print(f"{suite}: cannot read {path}: {err}")
            continue
        for case in root.iter("testcase"):
            for kind in ("failure", "error"):
                for el in case.findall(kind):
                    text = (el.get("message") or el.text or "").strip()
                    if len(text) > LIMIT:
                        text = text[:LIMIT] + " ..."
                    print(f"{suite}: {case.get('name')} {kind.upper()}: {text}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
