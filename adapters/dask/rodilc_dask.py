"""Run a rodilc study on a Dask cluster: plan, one task per point, collect.

    python adapters/dask/rodilc_dask.py experiments/studies/robustness.yaml \
        --output results/studies/robustness --local 2         # a LocalCluster here
    python adapters/dask/rodilc_dask.py STUDY --scheduler tcp://host:8786 ...

Each task runs `rodilc study run-point POINTS --index K --output DIR` in the folder
the plan was made in, so the workers need the same files (one machine, or a shared
file system) and the `rodilc` binary. The results are collected by
`rodilc study collect DIR`, the one-machine runner's own aggregation. On Slurm,
start the workers with dask-jobqueue's SLURMCluster and pass its scheduler address
(or build the cluster in Python and call `run_study`). See adapters/README.md.
"""

import argparse
import json
import os
import subprocess
import sys


def plan(rodilc, study, points_file, output, cwd):
    """Writes the study's points file and returns its points."""
    subprocess.run(
        [rodilc, "study", "plan", study, "-o", points_file, "--study-output", output],
        check=True,
        cwd=cwd,
    )
    with open(os.path.join(cwd, points_file)) as f:
        return [json.loads(line) for line in f if line.strip()]


def run_point(rodilc, points_file, index, output, threads, cwd):
    """One task: runs point `index` (a finished point is skipped) and reports."""
    done = subprocess.run(
        [rodilc, "study", "run-point", points_file, "--index", str(index),
         "--output", output, "--threads", str(threads)],
        capture_output=True,
        text=True,
        cwd=cwd,
    )
    return {"index": index, "returncode": done.returncode,
            "stdout": done.stdout, "stderr": done.stderr}


def run_study(client, rodilc, study, output, points_file=None, threads=1, cwd=None):
    """Plans `study`, runs every point as one task on `client`, collects `output`.

    Returns the tasks' reports (a failed point is in them, and in results.csv)."""
    cwd = os.path.abspath(cwd or os.getcwd())
    rodilc = os.path.abspath(rodilc) if os.path.sep in rodilc else rodilc
    points_file = points_file or os.path.join(output, "points.jsonl")
    os.makedirs(os.path.join(cwd, output), exist_ok=True)
    points = plan(rodilc, study, points_file, output, cwd)
    futures = [
        client.submit(run_point, rodilc, points_file, p["index"], output, threads, cwd,
                      key=f"rodilc-{p['study']}-{p['index']}", pure=False)
        for p in points
    ]
    reports = client.gather(futures)
    subprocess.run([rodilc, "study", "collect", output], check=True, cwd=cwd)
    return reports


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("study", help="the study file")
    parser.add_argument("--output", required=True, help="the study's output folder")
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--scheduler", help="address of a running Dask scheduler")
    where.add_argument("--local", type=int, metavar="WORKERS",
                       help="start a LocalCluster with this many single-threaded workers")
    parser.add_argument("--rodilc", default="rodilc", help="the rodilc binary")
    parser.add_argument("--threads", type=int, default=1, help="worker threads per point")
    args = parser.parse_args()
    from dask.distributed import Client, LocalCluster

    if args.local is not None:
        cluster = LocalCluster(n_workers=args.local, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        cluster, client = None, Client(args.scheduler)
    try:
        reports = run_study(client, args.rodilc, args.study, args.output, threads=args.threads)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    failed = [r for r in reports if r["returncode"] != 0]
    for r in failed:
        sys.stderr.write(f"error: point {r['index']}: {r['stderr'].strip()}\n")
    print(f"{len(reports) - len(failed)} of {len(reports)} points ran; results in {args.output}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
