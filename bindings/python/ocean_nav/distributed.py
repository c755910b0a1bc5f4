"""Evaluation sweeps and training episodes on Ray: beyond one machine.

Two commands (``python -m ocean_nav.distributed --help``):

``eval [--ray ADDRESS] [--workers N] [--shards K] -- <ocean-nav eval arguments>``
    Splits the evaluation's trials into ``K`` shards (units numbered in suite, then trial
    order, see ``src/evaluation/shard.rs``; shard k takes every K-th unit from k, so that each
    gets its share of costly suites), runs ``ocean-nav eval ... --shard k..N:K`` for each as a
    Ray task (one CPU, one thread each), and merges the per-trial results with
    ``ocean-nav eval ... --merge-shards``: the tables, JSON, CSV, trajectories and pictures in
    ``--out`` are those of the single-machine run with the same arguments, byte for byte.
    Wall-clock times are not in those files; this driver reports its own (plan, shards, merge)
    on stderr and, with ``--timings FILE``, as JSON.

``episode-runner [--ray ADDRESS] [--workers N]``
    The episode runner of ``ocean-nav-train train --episode-runner "CMD"``: the trainer writes
    one job per batch of episodes (the configuration, the round, the current weights), sends
    ``{"job": FILE, "count": N, "out": FILE}`` on this process's stdin, and reads
    ``{"ok": true}`` back on its stdout once ``FILE`` holds the N episodes in index order. The
    episodes are flown by ``ocean-nav-train episodes --job FILE --range A..B`` in Ray tasks;
    every episode is a function of the job and its index alone, so the trained model does not
    depend on the number of workers.

Without ``--ray`` a local Ray is started on this machine's cores (``--workers`` of them);
``--ray auto`` or ``--ray HOST:PORT`` joins a cluster started with ``ray start`` (README,
"Distributed runs"). Task inputs and outputs travel through Ray's object store, so the nodes
share no file system; each node needs the ``ocean-nav``/``ocean-nav-train`` binaries (found
through ``--bin-dir``, ``OCEAN_NAV_BIN_DIR``, ``PATH`` or this checkout's ``target/release``,
the same path on every node), the data files and the policy model the arguments name, at the
same paths, and this Python environment with Ray.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

#: Environment variables passed from the driver to every task's process (when set): where the
#: ONNX Runtime library, the data, the policy model and the native library are.
FORWARDED_ENV = ("ORT_DYLIB_PATH", "OCEAN_NAV_DATA_DIR", "OCEAN_NAV_POLICY", "OCEAN_NAV_FONT", "OCEAN_NAV_LIB")

#: Placeholder in a task's command line for its private working directory on the node.
WORK = "@WORK@"


def find_binary(name: str, bin_dir: Optional[str] = None) -> str:
    """Path of the ``name`` binary (``ocean-nav`` or ``ocean-nav-train``): in ``bin_dir``, else
    ``OCEAN_NAV_BIN_DIR``, else on ``PATH``, else this checkout's ``target/release``."""
    for directory in (bin_dir, os.environ.get("OCEAN_NAV_BIN_DIR")):
        if directory:
            path = Path(directory) / name
            if path.is_file():
                return str(path.resolve())
            raise FileNotFoundError(f"no {name} in {directory}")
    found = shutil.which(name)
    if found:
        return found
    checkout = Path(__file__).resolve().parents[3] / "target" / "release" / name
    if checkout.is_file():
        return str(checkout)
    raise FileNotFoundError(
        f"no {name} binary found: build it (cargo build --release --all-features) and pass --bin-dir or set OCEAN_NAV_BIN_DIR"
    )


def split_range(count: int, parts: int) -> List[Tuple[int, int]]:
    """``0..count`` as at most ``parts`` contiguous, non-empty ranges of near-equal length, in order."""
    parts = max(1, min(parts, count))
    base, extra = divmod(count, parts)
    ranges, start = [], 0
    for k in range(parts):
        end = start + base + (1 if k < extra else 0)
        ranges.append((start, end))
        start = end
    return ranges


def start_ray(address: Optional[str], workers: Optional[int], timeout_s: float = 120.0):
    """Connects to the cluster at ``address`` or starts a local Ray with ``workers`` CPUs (this
    machine's cores by default), without a dashboard. A start that takes longer than
    ``timeout_s`` ends the process (exit status 3) instead of hanging."""
    import ray

    def give_up():
        print(f"ocean_nav.distributed: Ray did not start within {timeout_s:.0f} s", file=sys.stderr, flush=True)
        os._exit(3)

    watchdog = threading.Timer(timeout_s, give_up)
    watchdog.daemon = True
    watchdog.start()
    try:
        common = dict(include_dashboard=False, log_to_driver=False, logging_level="warning")
        if address:
            ray.init(address=address, **common)
        else:
            ray.init(num_cpus=workers or os.cpu_count() or 1, **common)
    finally:
        watchdog.cancel()
    return ray


def _tasks(ray):
    """The Ray task, defined here so that it travels by value (it needs only the standard
    library on the workers, not this package)."""

    @ray.remote(num_cpus=1, max_retries=0)
    def run_command(argv, cwd, env, outputs, input_names, *input_blobs):
        import os as _os
        import shutil as _shutil
        import subprocess as _subprocess
        import tempfile as _tempfile
        import time as _time

        work = _tempfile.mkdtemp(prefix="ocean-nav-ray-")
        try:
            # The blobs are top-level arguments, so that Ray resolves object references.
            for name, data in zip(input_names, input_blobs):
                with open(_os.path.join(work, name), "wb") as f:
                    f.write(data)
            argv = [a.replace("@WORK@", work) for a in argv]
            full_env = dict(_os.environ)
            full_env.update(env)
            started = _time.monotonic()
            done = _subprocess.run(
                argv,
                cwd=cwd if _os.path.isdir(cwd) else work,
                env=full_env,
                stdout=_subprocess.PIPE,
                stderr=_subprocess.PIPE,
            )
            elapsed = _time.monotonic() - started
            if done.returncode != 0:
                tail = done.stderr.decode(errors="replace")[-4000:]
                raise RuntimeError(f"{' '.join(argv)} exited with {done.returncode}:\n{tail}")
            result = {}
            for name in outputs:
                with open(_os.path.join(work, name), "rb") as f:
                    result[name] = f.read()
            return result, elapsed
        finally:
            _shutil.rmtree(work, ignore_errors=True)

    return run_command


def _forwarded_env() -> Dict[str, str]:
    return {k: os.environ[k] for k in FORWARDED_ENV if os.environ.get(k)}


def _strip(args: Sequence[str], options: Dict[str, bool]) -> List[str]:
    """``args`` without the given options (name → takes a value)."""
    out, skip = [], False
    for a in args:
        if skip:
            skip = False
            continue
        name = a.split("=", 1)[0]
        if name in options:
            skip = options[name] and "=" not in a
            continue
        out.append(a)
    return out


def _run_local(argv: List[str], capture: bool = True) -> subprocess.CompletedProcess:
    done = subprocess.run(argv, stdout=subprocess.PIPE if capture else None, stderr=subprocess.PIPE)
    if done.returncode != 0:
        sys.stderr.write(done.stderr.decode(errors="replace"))
        raise SystemExit(f"ocean_nav.distributed: {' '.join(argv[:2])} ... exited with {done.returncode}")
    return done


def sharded_eval(
    eval_args: Sequence[str],
    *,
    address: Optional[str] = None,
    workers: Optional[int] = None,
    shards: Optional[int] = None,
    bin_dir: Optional[str] = None,
    keep_shards: Optional[str] = None,
) -> dict:
    """Runs ``ocean-nav eval <eval_args>`` as shards on Ray and merges them into the outputs the
    single run writes; returns the timings (s) and counts. The merge's stdout (the tables) is
    passed through."""
    binary = find_binary("ocean-nav", bin_dir)
    started = time.monotonic()
    work = Path(keep_shards) if keep_shards else Path(tempfile.mkdtemp(prefix="ocean-nav-shards-"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        plan_path = work / "plan.json"
        _run_local([binary, "eval", *eval_args, "--shard-plan", str(plan_path)])
        units = json.loads(plan_path.read_text())["units"]
        planned = time.monotonic()
        ray = start_ray(address, workers)
        try:
            cpus = int(ray.cluster_resources().get("CPU", 1))
            # Shard k flies units k, k + S, k + 2S, ... (round-robin over the suites' trials, so
            # that every shard gets its share of the costly suites).
            stride = max(1, min(units, shards or 4 * cpus))
            ranges = [(k, units, stride) for k in range(stride)]
            run_command = _tasks(ray)
            shard_args = _strip(eval_args, {"--threads": True, "--quiet": False})
            cwd, env = os.getcwd(), _forwarded_env()
            refs = [
                run_command.remote(
                    [binary, "eval", *shard_args, "--quiet", "--threads", "1", "--shard", f"{a}..{b}:{s}", "--shard-out", f"{WORK}/shard.json"],
                    cwd,
                    env,
                    ["shard.json"],
                    [],
                )
                for a, b, s in ranges
            ]
            ray_started = time.monotonic()
            files, task_s = [], []
            for (a, b, s), ref in zip(ranges, refs):
                out, elapsed = ray.get(ref)
                path = work / f"shard-{a}-{b}-{s}.json"
                path.write_bytes(out["shard.json"])
                files.append(str(path))
                task_s.append(elapsed)
        finally:
            ray.shutdown()
        flown = time.monotonic()
        done = subprocess.run([binary, "eval", *eval_args, "--merge-shards", ",".join(files)], stderr=subprocess.PIPE)
        if done.returncode != 0:
            sys.stderr.write(done.stderr.decode(errors="replace"))
            raise SystemExit(f"ocean_nav.distributed: the merge exited with {done.returncode}")
        merged = time.monotonic()
    finally:
        if not keep_shards:
            shutil.rmtree(work, ignore_errors=True)
    timings = {
        "units": units,
        "shards": len(ranges),
        "cpus": cpus,
        "plan_s": planned - started,
        "ray_start_s": ray_started - planned,
        "shards_s": flown - ray_started,
        "shard_task_s": task_s,
        "merge_s": merged - flown,
        "total_s": merged - started,
    }
    print(
        f"ocean_nav.distributed: {units} trial units in {len(ranges)} shards on {cpus} Ray CPUs: plan {timings['plan_s']:.1f} s, "
        f"Ray start {timings['ray_start_s']:.1f} s, shards {timings['shards_s']:.1f} s "
        f"(tasks {sum(task_s):.1f} s together), merge {timings['merge_s']:.1f} s, total {timings['total_s']:.1f} s",
        file=sys.stderr,
    )
    return timings


def episode_runner(*, address: Optional[str] = None, workers: Optional[int] = None, bin_dir: Optional[str] = None) -> None:
    """Serves the trainer's episode jobs (module docs) until its stdin closes."""
    # The protocol owns the original stdout; anything else written to fd 1 (Ray, children) goes
    # to stderr.
    protocol = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    binary = find_binary("ocean-nav-train", bin_dir)
    ray = start_ray(address, workers)
    try:
        cpus = int(ray.cluster_resources().get("CPU", 1))
        run_command = _tasks(ray)
        cwd, env = os.getcwd(), _forwarded_env()
        for line in sys.stdin:
            if not line.strip():
                continue
            try:
                request = json.loads(line)
                job = Path(request["job"]).read_bytes()
                count = int(request["count"])
                job_ref = ray.put(job)
                # One task per episode up to twice the CPUs, so that uneven episodes balance.
                ranges = split_range(count, 2 * cpus) if count else []
                refs = [
                    run_command.remote(
                        [binary, "episodes", "--job", f"{WORK}/job.json", "--range", f"{a}..{b}", "--out", f"{WORK}/out.jsonl"],
                        cwd,
                        env,
                        ["out.jsonl"],
                        ["job.json"],
                        job_ref,
                    )
                    for a, b in ranges
                ]
                with open(request["out"], "wb") as out:
                    for ref in refs:
                        out.write(ray.get(ref)[0]["out.jsonl"])
                protocol.write(json.dumps({"ok": True}) + "\n")
            except Exception as e:  # reported to the trainer, which fails the round with it
                protocol.write(json.dumps({"ok": False, "error": f"{type(e).__name__}: {e}"}) + "\n")
    finally:
        ray.shutdown()


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The command line (module docs)."""
    parser = argparse.ArgumentParser(prog="python -m ocean_nav.distributed", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p):
        p.add_argument("--ray", metavar="ADDRESS", help="Ray cluster to join (`auto`, HOST:PORT); default: start a local Ray")
        p.add_argument("--workers", type=int, help="CPUs of the local Ray (default: this machine's cores)")
        p.add_argument("--bin-dir", help="directory of the ocean-nav binaries (default: $OCEAN_NAV_BIN_DIR, PATH, target/release)")

    e = sub.add_parser("eval", help="a sharded `ocean-nav eval`; its arguments follow `--`")
    common(e)
    e.add_argument("--shards", type=int, help="number of trial ranges (default: 4 per Ray CPU)")
    e.add_argument("--keep-shards", metavar="DIR", help="keep the plan and shard files in DIR")
    e.add_argument("--timings", metavar="FILE", help="write the driver's timings as JSON")
    e.add_argument("eval_args", nargs=argparse.REMAINDER, help="-- then the arguments of `ocean-nav eval`")
    r = sub.add_parser("episode-runner", help="serve `ocean-nav-train train --episode-runner` jobs on stdin/stdout")
    common(r)
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error("--workers must be at least 1")
    if args.command == "eval":
        eval_args = list(args.eval_args)
        if eval_args[:1] == ["--"]:
            eval_args = eval_args[1:]
        timings = sharded_eval(
            eval_args, address=args.ray, workers=args.workers, shards=args.shards, bin_dir=args.bin_dir, keep_shards=args.keep_shards
        )
        if args.timings:
            Path(args.timings).write_text(json.dumps(timings, indent=1))
        return 0
    episode_runner(address=args.ray, workers=args.workers, bin_dir=args.bin_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
