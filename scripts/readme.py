#!/usr/bin/env python3
"""Runs the README's shell examples against a live server and checks what they say.

    python3 scripts/readme.py --url http://127.0.0.1:PORT [README.md]

Every ```sh block that talks to `localhost:8080` is split into statements (a statement ends at
a line outside single quotes that does not end in a backslash) and run with bash, in order, in
one scratch folder (so a file one statement writes is there for the next), with
`localhost:8080` replaced by the given URL. Two checks per statement:

- every HTTP answer is 2xx, unless the statement's output is given below it and matches
  (the README's error examples);
- an output given below a statement, as comment lines starting `# {` or `# [` (continued by
  lines starting `#  `), is what the statement prints, compared as JSON (numbers to a relative
  1e-12, so that the check does not depend on the build's last bits).

Exits non-zero, naming the README line, when any statement fails a check.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

# A curl that also reports each answer's status on stderr, on a line of its own.
PRELUDE = r"""
curl() { command curl --write-out '%{stderr}\nreadme-http-status %{http_code}\n' "$@"; }
"""


def blocks(text):
    """(first line number, lines) of every ```sh block."""
    out, current, start = [], None, 0
    for number, line in enumerate(text.splitlines(), 1):
        if current is None:
            if line.strip() == "```sh":
                current, start = [], number + 1
        elif line.strip() == "```":
            out.append((start, current))
            current = None
        else:
            current.append(line)
    return out


def statements(start, lines):
    """(line number, command text, expected output or None) of a block's statements."""
    out, i = [], 0
    while i < len(lines):
        line = lines[i]
        if not line.strip() or line.lstrip().startswith("#"):
            i += 1
            continue
        first, command, quoted = start + i, [], False
        while i < len(lines):
            command.append(lines[i])
            quoted ^= lines[i].count("'") % 2 == 1
            i += 1
            if not quoted and not lines[i - 1].rstrip().endswith("\\"):
                break
        expected = None
        if i < len(lines) and re.match(r"# [\[{]", lines[i]):
            parts = [lines[i][2:]]
            i += 1
            while i < len(lines) and lines[i].startswith("#  "):
                parts.append(lines[i][2:].strip())
                i += 1
            expected = "".join(parts)
        out.append((first, "\n".join(command), expected))
    return out


def same(a, b):
    """Whether two JSON values are equal, numbers to a relative 1e-12."""
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return abs(a - b) <= 1e-12 * max(abs(a), abs(b))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    return a == b


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--url", required=True, help="the live server, e.g. http://127.0.0.1:8080")
    parser.add_argument("readme", nargs="?", default="README.md")
    args = parser.parse_args()
    text = open(args.readme, encoding="utf-8").read()
    host = args.url.removeprefix("http://").rstrip("/")
    failures, count = [], 0
    with tempfile.TemporaryDirectory(prefix="laserkin-readme.") as scratch:
        for start, lines in blocks(text):
            if not any("localhost:8080" in line for line in lines):
                continue
            for number, command, expected in statements(start, lines):
                count += 1
                script = PRELUDE + command.replace("localhost:8080", host)
                run = subprocess.run(
                    ["bash", "-c", script], cwd=scratch, capture_output=True, text=True, timeout=300
                )
                statuses = [int(s) for s in re.findall(r"^readme-http-status (\d+)$", run.stderr, re.M)]
                stdout = run.stdout.strip()
                problem = None
                if expected is not None:
                    try:
                        matches = same(json.loads(stdout), json.loads(expected))
                    except json.JSONDecodeError:
                        matches = stdout == expected
                    if not matches:
                        problem = f"prints\n    {stdout[:600]}\n  the README says\n    {expected}"
                if problem is None and expected is None:
                    bad = [s for s in statuses if not 200 <= s < 300]
                    if bad:
                        problem = f"answered HTTP {bad} (output: {stdout[:300]})"
                if problem is None and not statuses and "localhost:8080" in command:
                    problem = f"made no HTTP request (exit {run.returncode}, stderr: {run.stderr[:300]})"
                first = command.splitlines()[0][:90]
                if problem:
                    failures.append(number)
                    print(f"README.md:{number}: FAIL {first}\n  {problem}")
                else:
                    print(f"README.md:{number}: ok {statuses} {first}")
        print(f"readme: {count - len(failures)} of {count} statements ok")
    if count == 0:
        print("readme: no statement found")
        return 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
