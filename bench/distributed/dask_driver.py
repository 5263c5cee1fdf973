#!/usr/bin/env python3
"""rastergi's long runs as tasks on a Dask cluster (Debian's python3-distributed).

  reference: the K parts of one reference render (`rastergi reference --part I/K`),
      merged with `rastergi merge` into the files one run writes, bit for bit;
  sweep: the points of the speed-against-error sweep (`rastergi bench --sweep --task N`),
      collected with `bench --sweep --collect` into sweep.csv, the plot and the table.

    python3 bench/distributed/dask_driver.py reference SCENE --spp N --parts K -o OUT
    python3 bench/distributed/dask_driver.py sweep SCENE [--grid quick] -o OUT
        [--scheduler tcp://HOST:8786] [--workers W] [--rastergi PATH] [--retries R]

Without --scheduler it starts a local cluster of --workers processes (default 2 for a
reference, 1 for a sweep: tasks that share a machine's cores would slow each other's
timings). Each task ships the scene's folder (its stored reference included) as a tar,
so the workers need no shared file system, and checks the worker's `rastergi
--version` first: every worker must run the same rastergi. A failed task is retried; a
worker lost mid-task loses only that task, which Dask runs again elsewhere. Progress is
printed as tasks finish; their folders are kept in OUT/parts/ or OUT/tasks/.
"""
import argparse
import ctypes
import io
import os
import shutil
import signal
import socket
import subprocess
import sys
import tarfile
import tempfile
import time


def _die_with_parent():
    # The worker's rastergi dies with it: a killed worker leaves no orphan rendering.
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def tar_folder(path):
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as t:
        t.add(path, arcname=".")
    return buf.getvalue()


def untar(data, dest):
    with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as t:
        for m in t.getmembers():
            target = os.path.realpath(os.path.join(dest, m.name))
            if not target.startswith(os.path.realpath(dest)):
                raise ValueError(f"unsafe path in archive: {m.name}")
        t.extractall(dest)


def rastergi_version(rastergi):
    out = subprocess.run([rastergi, "--version"], capture_output=True, text=True, check=True)
    return out.stdout.strip()


def run_task(scene_tar, scene_name, rastergi, version, label, args):
    """On a worker: unpack the scene, run `rastergi ARGS... -o OUT` with {scene} in ARGS
    standing for the scene's path there; returns OUT as a tar and the worker's host."""
    host = socket.gethostname()
    got = rastergi_version(rastergi)
    if got != version:
        raise RuntimeError(f"{host}: {rastergi} is '{got}', not '{version}'")
    tmp = tempfile.mkdtemp(prefix="rastergi-task-")
    try:
        untar(scene_tar, os.path.join(tmp, "scene"))
        out = os.path.join(tmp, "out")
        scene = os.path.join(tmp, "scene", scene_name)
        cmd = [rastergi, "-q"] + [scene if a == "{scene}" else a for a in args] + ["-o", out]
        r = subprocess.run(cmd, capture_output=True, text=True, preexec_fn=_die_with_parent)
        if r.returncode != 0:
            raise RuntimeError(f"{label} on {host}: {' '.join(cmd)}: "
                               f"{r.stderr.strip() or r.stdout.strip()}")
        return tar_folder(out), host
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run_tasks(a, tasks, folder):
    """Runs (label, args) tasks on the cluster; returns their output folders under
    OUT/folder, in task order."""
    from distributed import Client, LocalCluster, as_completed

    rastergi = os.path.abspath(a.rastergi) if os.path.exists(a.rastergi) else a.rastergi
    version = rastergi_version(rastergi)
    scene = a.scene.rstrip("/")
    scene_dir, name = (scene, "scene.json") if os.path.isdir(scene) else os.path.split(scene)
    cluster = None
    if a.scheduler:
        client = Client(a.scheduler)
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    dirs = [None] * len(tasks)
    try:
        t0 = time.time()
        scene_future = client.scatter(tar_folder(scene_dir or "."), broadcast=True)
        futures = [client.submit(run_task, scene_future, name, rastergi, version, label, args,
                                 key=f"rastergi-{label.replace(' ', '-')}-{t0}",
                                 retries=a.retries, pure=False)
                   for label, args in tasks]
        if a.kill_a_worker_after is not None:
            time.sleep(a.kill_a_worker_after)
            pids = client.run(os.getpid)
            victim = sorted(pids)[0]
            print(f"dask_driver: killing worker {victim} (pid {pids[victim]})", flush=True)
            os.kill(pids[victim], signal.SIGKILL)
        for n, fut in enumerate(as_completed(futures), 1):
            data, host = fut.result()
            i = futures.index(fut)
            d = os.path.join(a.output, folder, tasks[i][0].replace(" ", "-").replace("/", "-of-"))
            shutil.rmtree(d, ignore_errors=True)
            untar(data, d)
            dirs[i] = d
            print(f"dask_driver: {tasks[i][0]} done on {host} ({n}/{len(tasks)}, "
                  f"{time.time() - t0:.1f} s)", flush=True)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return rastergi, dirs


def reference(a):
    args = ["reference", "{scene}", "--spp", str(a.spp), "--seed", str(a.seed)]
    for flag, v in (("--max-depth", a.max_depth), ("--width", a.width), ("--height", a.height)):
        if v is not None:
            args += [flag, str(v)]
    tasks = [(f"part {i + 1}/{a.parts}", args + ["--part", f"{i + 1}/{a.parts}"])
             for i in range(a.parts)]
    rastergi, dirs = run_tasks(a, tasks, "parts")
    return subprocess.run([rastergi, "merge", *dirs, "-o", a.output]).returncode


def sweep(a):
    rastergi = os.path.abspath(a.rastergi) if os.path.exists(a.rastergi) else a.rastergi
    base = ["bench", "{scene}", "--sweep", "--grid", a.grid, "--pt-max-spp", str(a.pt_max_spp)]
    # The task list comes from rastergi itself, so it always matches its grid.
    listed = subprocess.run([rastergi, "-q", "bench", a.scene, "--sweep", "--grid", a.grid,
                             "--pt-max-spp", str(a.pt_max_spp), "--list-tasks", "-o", "x"],
                            capture_output=True, text=True, check=True).stdout.split("\n")
    tasks = [(f"task {i}", base + ["--task", str(i)]) for i in range(len([l for l in listed if l]))]
    rastergi, dirs = run_tasks(a, tasks, "tasks")
    return subprocess.run([rastergi, "-q", "bench", "--sweep", "-o", a.output, "--collect",
                           *dirs]).returncode


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="mode", required=True)
    for mode in ("reference", "sweep"):
        q = sub.add_parser(mode)
        q.add_argument("scene", help="scene JSON (or its folder), glTF or Mitsuba XML")
        q.add_argument("-o", "--output", required=True)
        q.add_argument("--scheduler", help="a running Dask scheduler (default: a local cluster)")
        q.add_argument("--workers", type=int, default=2 if mode == "reference" else 1,
                       help="the local cluster's worker processes")
        q.add_argument("--retries", type=int, default=2, help="retries of a failed task")
        q.add_argument("--rastergi", default=shutil.which("rastergi") or "build/rastergi",
                       help="the rastergi binary, on every worker at this path")
        q.add_argument("--kill-a-worker-after", type=float, metavar="S",
                       help="(for the tests) kill one worker process S seconds in")
        if mode == "reference":
            q.add_argument("--spp", type=int, required=True)
            q.add_argument("--parts", type=int, required=True, help="tasks: parts of the run")
            q.add_argument("--seed", type=int, default=1)
            q.add_argument("--max-depth", type=int)
            q.add_argument("--width", type=int)
            q.add_argument("--height", type=int)
        else:
            q.add_argument("--grid", default="full", choices=["full", "quick"])
            q.add_argument("--pt-max-spp", type=int, default=4096)
    a = p.parse_args(argv)
    return reference(a) if a.mode == "reference" else sweep(a)


if __name__ == "__main__":
    sys.exit(main())
