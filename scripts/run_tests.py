#!/usr/bin/env python3
"""Runs the workspace's test binaries two at a time, the longest first.

`cargo test` runs one test binary after another; many of ours spend most of
their time in one single-threaded tool (nextpnr, a simulator, Yosys), so
one of the machine's two cores idles. This runner takes the binaries that
`cargo test --workspace --no-run --message-format=json` built (read from
stdin), runs them as cargo would (working directory = the package's root,
CARGO_MANIFEST_DIR set), JOBS at a time (default 2, `JCSERVO_TEST_JOBS`),
the ones known to be long first. Each binary's output is printed whole when
it ends; at the end a table of wall times, and exit status 1 if any failed.

Usage: cargo test --workspace --no-run --message-format=json | scripts/run_tests.py
"""

import json
import os
import subprocess
import sys
import threading
import time

# the longest binaries, longest first (measured on the 2-core CI machine
# kind); any other binary runs after these, in name order
LONG_FIRST = [
    "build_cli", "cosim_hdl_loop", "cosim_hdl_cli", "core_equiv", "blocks_formal",
    "board_contract", "cosim_homing", "core_wrap", "cosim_fault_injection",
    "emit_sim_blocks", "encoder_equiv", "cosim_replay", "sampler_equiv",
    "flow_fixtures", "core_hdl", "experiments_cli", "board_lint", "cosim_fast_forward",
    "core_power_on", "floating_soak", "emit_t0", "read_exemption", "emit_blocks",
    "core_mutants",
]


def binaries(lines):
    """(name, package, executable, package dir) of every test executable."""
    out = []
    for line in lines:
        line = line.strip()
        if not line.startswith("{"):
            continue
        m = json.loads(line)
        if m.get("reason") != "compiler-artifact" or not m.get("executable"):
            continue
        if not m.get("profile", {}).get("test"):
            continue
        t = m["target"]
        kind = t["kind"][0]
        name = t["name"] if kind == "test" else f"{t['name']} ({kind})"
        pkg_dir = os.path.dirname(m["manifest_path"])
        out.append((name, m["package_id"], m["executable"], pkg_dir))
    return out


def order(b):
    name = b[0]
    return (LONG_FIRST.index(name), "") if name in LONG_FIRST else (len(LONG_FIRST), name)


def main():
    todo = sorted(binaries(sys.stdin), key=order)
    if not todo:
        print("error: no test binaries in the input", file=sys.stderr)
        return 1
    jobs = int(os.environ.get("JCSERVO_TEST_JOBS", "2"))
    lock = threading.Lock()
    results = []
    queue = list(todo)
    t_start = time.monotonic()

    def worker():
        while True:
            with lock:
                if not queue:
                    return
                name, _pkg, exe, pkg_dir = queue.pop(0)
            env = dict(os.environ, CARGO_MANIFEST_DIR=pkg_dir)
            t0 = time.monotonic()
            r = subprocess.run([exe], cwd=pkg_dir, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, errors="replace")
            dt = time.monotonic() - t0
            with lock:
                status = "ok" if r.returncode == 0 else f"FAILED (exit {r.returncode})"
                print(f"\n── {name}: {status} in {dt:.1f} s "
                      f"[t = {time.monotonic() - t_start:.0f} s]", flush=True)
                print(r.stdout, end="", flush=True)
                results.append((name, r.returncode, dt))

    threads = [threading.Thread(target=worker) for _ in range(jobs)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    failed = [n for n, rc, _ in results if rc != 0]
    print(f"\n== {len(results)} test binaries in {time.monotonic() - t_start:.0f} s, "
          f"{jobs} at a time; the 12 longest:")
    for n, rc, dt in sorted(results, key=lambda r: -r[2])[:12]:
        print(f"  {dt:7.1f} s  {n}{'' if rc == 0 else '  FAILED'}")
    if failed:
        print(f"error: {len(failed)} test binaries failed: {', '.join(failed)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
