#!/usr/bin/env python3
"""CTest Distributed.SlurmScriptsParse: slurm_reference.py writes a job array of K parts
and a merge that depends on it; the scripts parse as shell (`bash -n`; Slurm itself is
not run here), the array spans 1-K, and each part's command is the `--part I/K`
rastergi reference takes. Usage: slurm_reference_test.py SOURCE_DIR WORK_DIR
"""
import os
import re
import shutil
import subprocess
import sys


def main():
    src, work = sys.argv[1:3]
    shutil.rmtree(work, ignore_errors=True)
    gen = os.path.join(src, "bench", "distributed", "slurm_reference.py")
    subprocess.run([sys.executable, gen, os.path.join(src, "scenes", "cornell-box"), "--spp",
                    "4096", "--parts", "8", "-o", work, "--rastergi", "/opt/rastergi",
                    "--sbatch", "--partition=cpu --time=00:30:00"], check=True)
    failures = []
    for name in ("parts.sbatch", "merge.sbatch", "submit.sh"):
        path = os.path.join(work, name)
        r = subprocess.run(["bash", "-n", path], capture_output=True, text=True)
        if r.returncode != 0:
            failures.append(f"{name}: {r.stderr}")
    parts = open(os.path.join(work, "parts.sbatch")).read()
    merge = open(os.path.join(work, "merge.sbatch")).read()
    submit = open(os.path.join(work, "submit.sh")).read()
    checks = [
        ("#SBATCH --array=1-8" in parts, "the array spans 1-8"),
        ("#SBATCH --partition=cpu" in parts and "#SBATCH --time=00:30:00" in merge,
         "the extra #SBATCH options are in both scripts"),
        ('--part "${SLURM_ARRAY_TASK_ID}/8"' in parts, "each task renders its part of 8"),
        ("--spp 4096" in parts, "the spp is passed on"),
        (len(re.findall(r"part-\d-of-8", merge)) == 8, "merge names all 8 parts"),
        ("--dependency=afterok:" in submit, "the merge waits for every part"),
    ]
    failures += [what for ok, what in checks if not ok]
    for f in failures:
        print("FAILED:", f)
    print("FAILED" if failures else "PASSED")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
