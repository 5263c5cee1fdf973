#!/usr/bin/env python3
"""CTest Distributed.DaskReference: a reference of the Cornell box in 4 parts on a local
Dask cluster of 2 worker processes gives the EXRs of the single run byte for byte;
merged in reverse order, too; and again with a worker killed mid-run (its task is run
again). Usage: dask_reference_test.py RASTERGI SOURCE_DIR WORK_DIR
"""
import hashlib
import os
import shutil
import subprocess
import sys

FILES = ["total.exr", "emitted.exr", "direct.exr", "caustic.exr", "indirect.exr", "variance.exr"]


def digests(d):
    return {f: hashlib.sha256(open(os.path.join(d, f), "rb").read()).hexdigest() for f in FILES}


def run(cmd):
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def main():
    rastergi, src, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    scene = os.path.join(src, "scenes", "cornell-box")
    settings = ["--spp", "1024", "--width", "64", "--height", "64", "--seed", "7"]
    driver = [sys.executable, os.path.join(src, "bench", "distributed", "dask_driver.py"), "reference",
              scene, "--parts", "4", "--workers", "2", "--rastergi", rastergi] + settings
    single = os.path.join(work, "single")
    run([rastergi, "-q", "reference", scene, "-o", single] + settings)
    want = digests(single)
    for f in FILES:
        print(f"single run {f}: sha256 {want[f]}")
    failures = 0

    def check(label, d):
        nonlocal failures
        got = digests(d)
        for f in FILES:
            ok = got[f] == want[f]
            failures += not ok
            print(f"{label} {f}: sha256 {got[f]} {'same' if ok else 'DIFFERENT'}")

    dask = os.path.join(work, "dask")
    run(driver + ["-o", dask])
    check("dask, 4 parts", dask)
    parts = sorted(os.listdir(os.path.join(dask, "parts")))
    reverse = os.path.join(work, "reverse")
    run([rastergi, "merge"] + [os.path.join(dask, "parts", p) for p in reversed(parts)]
        + ["-o", reverse])
    check("merged in reverse order", reverse)
    killed = os.path.join(work, "killed")
    run(driver + ["-o", killed, "--kill-a-worker-after", "1.5"])
    check("a worker killed", killed)
    # A missing part is refused, naming it.
    r = subprocess.run([rastergi, "merge"] + [os.path.join(dask, "parts", p) for p in parts[:3]]
                       + ["-o", os.path.join(work, "missing")], capture_output=True, text=True)
    if r.returncode != 1 or "part(s) 4 of 4 missing" not in r.stderr:
        print(f"merge of 3 parts: exit {r.returncode}: {r.stderr}")
        failures += 1
    print("FAILED" if failures else "PASSED")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
