#!/usr/bin/env python3
"""A reference render as a Slurm job array, for sites that run Slurm rather than Dask:
writes OUT/parts.sbatch (array index I renders part I of K with `rastergi reference
--part I/K`), OUT/merge.sbatch (`rastergi merge` of all K) and OUT/submit.sh, which
submits the array and the merge as a job that runs after every part succeeded:

    python3 bench/distributed/slurm_reference.py SCENE --spp N --parts K -o OUT \\
        [--rastergi /path/to/rastergi] [--sbatch "--partition=cpu --time=01:00:00"]
    sh OUT/submit.sh

The nodes must see SCENE, OUT and rastergi at the same paths (a shared file system, as
Slurm sites have); the K parts merge to the bits of the single run.
"""
import argparse
import os
import shlex
import shutil
import sys


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scene")
    p.add_argument("--spp", type=int, required=True)
    p.add_argument("--parts", type=int, required=True)
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--max-depth", type=int)
    p.add_argument("--width", type=int)
    p.add_argument("--height", type=int)
    p.add_argument("--rastergi", default=shutil.which("rastergi") or "build/rastergi")
    p.add_argument("--sbatch", default="", help="extra #SBATCH options, e.g. --partition=cpu")
    a = p.parse_args(argv)
    if a.parts < 1:
        p.error("--parts must be at least 1")
    out = os.path.abspath(a.output)
    rastergi = os.path.abspath(a.rastergi) if os.path.exists(a.rastergi) else a.rastergi
    scene = os.path.abspath(a.scene)
    args = ["--spp", str(a.spp), "--seed", str(a.seed)]
    for flag, v in (("--max-depth", a.max_depth), ("--width", a.width), ("--height", a.height)):
        if v is not None:
            args += [flag, str(v)]
    extra = "".join(f"#SBATCH {o}\n" for o in shlex.split(a.sbatch))
    os.makedirs(os.path.join(out, "parts"), exist_ok=True)
    k = a.parts
    part = os.path.join(out, "parts", f"part-${{SLURM_ARRAY_TASK_ID}}-of-{k}")
    with open(os.path.join(out, "parts.sbatch"), "w") as f:
        f.write(f"""#!/bin/bash
#SBATCH --job-name=rastergi-reference-parts
#SBATCH --array=1-{k}
#SBATCH --ntasks=1
#SBATCH --output={out}/parts/slurm-%A_%a.log
{extra}set -euo pipefail
{shlex.quote(rastergi)} -q reference {shlex.quote(scene)} {" ".join(args)} \\
  --part "${{SLURM_ARRAY_TASK_ID}}/{k}" -o "{part}"
""")
    parts = " ".join(shlex.quote(os.path.join(out, "parts", f"part-{i}-of-{k}"))
                     for i in range(1, k + 1))
    with open(os.path.join(out, "merge.sbatch"), "w") as f:
        f.write(f"""#!/bin/bash
#SBATCH --job-name=rastergi-reference-merge
#SBATCH --ntasks=1
#SBATCH --output={out}/slurm-merge-%j.log
{extra}set -euo pipefail
{shlex.quote(rastergi)} merge {parts} -o {shlex.quote(out)}
""")
    with open(os.path.join(out, "submit.sh"), "w") as f:
        f.write(f"""#!/bin/sh
# The parts as one job array, then the merge once all of them have succeeded.
set -eu
array=$(sbatch --parsable {shlex.quote(os.path.join(out, "parts.sbatch"))})
sbatch --dependency=afterok:"${{array%%;*}}" {shlex.quote(os.path.join(out, "merge.sbatch"))}
""")
    print(f"wrote {out}/{{parts.sbatch,merge.sbatch,submit.sh}}: sh {out}/submit.sh submits "
          f"{k} parts and their merge")
    return 0


if __name__ == "__main__":
    sys.exit(main())
