#!/usr/bin/env python3
"""Runs `skelgi info` on scene files (`skelgi estimate --points` on .csv files) and checks how each ends.

Rejected inputs (the default) must exit with code 1, print exactly one line on stderr starting with
"skelgi: error:" that names the input (and, when manifest.json gives one, contains the expected
fragment), finish within --time-limit seconds and stay under --memory-mb of memory. With --accept the
inputs must load (exit 0) under the same limits, and when the manifest gives a fragment for one, a warning
line (stdout or stderr) must contain it. Standard library only.
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import time


def run_one(skelgi, spec, args, expected_fragment):
    limit_bytes = args.memory_mb * 1024 * 1024

    def limit():
        # An address-space cap makes a runaway allocation fail inside the child instead of swapping the
        # machine; sanitizer builds reserve terabytes of shadow memory, so they rely on the RSS check.
        if not args.no_address_limit:
            resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))

    # Scene files go to `skelgi info`; query-point CSVs to the command that reads them (it parses the
    # points before it loads the scene, so a bad CSV is rejected at once).
    if spec.endswith(".csv"):
        cmd = [skelgi, "estimate", "builtin:cornell", "--points", spec]
    else:
        cmd = [skelgi, "info", spec] + args.extra
    start = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=limit)
    try:
        out, err = proc.communicate(timeout=args.time_limit)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        return f"took longer than {args.time_limit} s"
    elapsed = time.monotonic() - start
    text = err.decode("utf-8", "replace")
    lines = [line for line in text.splitlines() if line.strip()]
    if args.accept:
        if proc.returncode != 0:
            return f"exit code {proc.returncode}, expected 0: {text.strip()}"
        warnings = [line for line in (out.decode("utf-8", "replace") + text).splitlines() if "warning" in line]
        if expected_fragment and not any(expected_fragment in line for line in warnings):
            return f"no warning contains {expected_fragment!r}: {warnings!r}"
        return None
    if proc.returncode != 1:
        return f"exit code {proc.returncode}, expected 1 (stderr: {text.strip()[:200]!r})"
    if len(lines) != 1 or not lines[0].startswith("skelgi: error: "):
        return f"expected one 'skelgi: error:' line on stderr, got {text.strip()[:300]!r}"
    name = os.path.basename(spec)
    if name not in lines[0]:
        return f"message does not name the input {name!r}: {lines[0]!r}"
    if expected_fragment and expected_fragment not in lines[0]:
        return f"message lacks {expected_fragment!r}: {lines[0]!r}"
    if elapsed > args.time_limit:
        return f"took {elapsed:.2f} s"
    return None


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("skelgi")
    p.add_argument("inputs", nargs="+", help="scene files, folders (every file in them) or builtin: specs")
    p.add_argument("--accept", action="store_true", help="the inputs must load instead")
    p.add_argument("--manifest", help="JSON object: file name -> expected message fragment")
    p.add_argument("--time-limit", type=float, default=2.0)
    p.add_argument("--memory-mb", type=int, default=1024)
    p.add_argument("--no-address-limit", action="store_true")
    p.add_argument("--extra", nargs="*", default=[], help="more arguments for skelgi info")
    args = p.parse_args()

    manifest = {}
    if args.manifest:
        with open(args.manifest, encoding="utf-8") as f:
            manifest = json.load(f)
    specs = []
    for item in args.inputs:
        if os.path.isdir(item):
            for name in sorted(os.listdir(item)):
                path = os.path.join(item, name)
                # With a manifest, a folder contributes only the cases it lists (not their side files).
                if os.path.isfile(path) and (not manifest or name in manifest):
                    specs.append(path)
        else:
            specs.append(item)
    if manifest:
        missing = [name for name in manifest if not any(os.path.basename(s) == name for s in specs)]
        if missing:
            print(f"manifest lists files that are not there: {missing[:5]}", file=sys.stderr)
            return 1

    failures = 0
    slowest = (0.0, "")
    peak_kb = (0, "")
    for spec in specs:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.monotonic()
        problem = run_one(args.skelgi, spec, args, manifest.get(os.path.basename(spec), ""))
        elapsed = time.monotonic() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        # RUSAGE_CHILDREN's maxrss is the largest child so far: it grows only when this child set a record.
        if after.ru_maxrss > before.ru_maxrss:
            peak_kb = (after.ru_maxrss, spec)
        if problem is None and after.ru_maxrss > before.ru_maxrss and after.ru_maxrss > args.memory_mb * 1024:
            problem = f"used {after.ru_maxrss // 1024} MB"
        slowest = max(slowest, (elapsed, spec))
        if problem:
            failures += 1
            print(f"FAIL {spec}: {problem}")
    print(f"{len(specs) - failures}/{len(specs)} inputs {'loaded' if args.accept else 'rejected cleanly'}; "
          f"slowest {slowest[0]:.3f} s ({os.path.basename(slowest[1])}), "
          f"peak memory {peak_kb[0] // 1024} MB ({os.path.basename(peak_kb[1])})")
    return 1 if failures or not specs else 0


if __name__ == "__main__":
    sys.exit(main())
