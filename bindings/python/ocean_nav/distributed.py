"""Evaluation sweeps and training episodes on Ray: beyond one machine.

Two commands (``python -m ocean_nav.distributed --help``):

``eval [--ray ADDRESS] [--workers N] [--shards K] -- <ocean-nav eval arguments>``
    Splits the evaluation's trials into ``K`` shards (units numbered in suite, then trial
    order, see ``src/evaluation/shard.rs``; shard k takes every K-th unit from k, so that each
    gets its share of costly suites), runs ``ocean-nav eval ... --shard k..N:K`` for each as a
    Ray task (one CPU, one thread each; at most ``--workers`` at once, the next one as soon as
    one finishes), and merges the per-trial results, in shard order, with
    ``ocean-nav eval ... --merge-shards``: the tables, JSON, CSV, trajectories and pictures in
    ``--out`` are those of the single-machine run with the same arguments, byte for byte.
    Wall-clock times are not in those files; this driver reports its own (plan, shards, merge)
    on stderr and, with ``--timings FILE``, as JSON.

``bench [--workers 1,2] [--repeat R] [--fresh-ray] -- <ocean-nav eval arguments>``
    The same sharded evaluation with 1 and 2 workers on one local Ray started once (the same
    shards in both): both times, their ratio, the time outside the tasks, and the CPU time of
    the tasks, of Ray's own processes and of the driver (``scripts/bench-ray.sh``).

``episode-runner [--ray ADDRESS] [--workers N]``
    The episode runner of ``ocean-nav-train train --episode-runner "CMD"``: the trainer writes
    one job per batch of episodes (the configuration, the round, the current weights), sends
    ``{"job": FILE, "count": N, "out": FILE}`` on this process's stdin, and reads
    ``{"ok": true}`` back on its stdout once ``FILE`` holds the N episodes in index order. The
    episodes are flown by ``ocean-nav-train episodes --job FILE --range A..B`` in Ray tasks;
    every episode is a function of the job and its index alone, so the trained model does not
    depend on the number of workers. A request's ``"timeout_s"`` bounds the batch: ranges not
    done by then are killed and the answer names them (``{"ok": false, "error": ...}``).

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


#: Ray's settings for a local start. Ray runs its workers, and so the commands a task starts, at
#: nice 15 (`worker_niceness`), below its own processes and everything else on the machine:
#: then every wake-up of Ray's GCS, raylet and log monitor, of this driver or of any other
#: process preempts a task's command (measured here with 2 workers on 2 cores: each command
#: used 8 % more CPU time and ran 10 % longer than the same command with 2 plain processes).
#: The commands are the work, so they run at the driver's own priority. For a cluster started
#: with `ray start`, the same is `RAY_worker_niceness=0 ray start ...` on each node.
LOCAL_SYSTEM_CONFIG = {"worker_niceness": 0}


def start_ray(address: Optional[str], workers: Optional[int], timeout_s: float = 150.0):
    """Connects to the cluster at ``address`` or starts a local Ray with ``workers`` CPUs (this
    machine's cores by default), without a dashboard, with [`LOCAL_SYSTEM_CONFIG`]. A local
    start whose raylet misses Ray's own 30 s to register is tried once more; a start that takes
    longer than ``timeout_s`` in all ends the process (exit status 3) instead of hanging."""
    import ray

    def give_up():
        print(f"ocean_nav.distributed: Ray did not start within {timeout_s:.0f} s", file=sys.stderr, flush=True)
        os._exit(3)

    watchdog = threading.Timer(timeout_s, give_up)
    watchdog.daemon = True
    watchdog.start()
    try:
        common = dict(include_dashboard=False, log_to_driver=False, logging_level="warning")
        for attempt in range(2):
            try:
                if address:
                    ray.init(address=address, **common)
                else:
                    ray.init(num_cpus=workers or os.cpu_count() or 1, _system_config=LOCAL_SYSTEM_CONFIG, **common)
                break
            except Exception as e:
                # Ray gives its raylet 30 s to register and its agents 15 s to start (the raylet
                # aborts otherwise, ray-project/ray#65983), which an overloaded machine can
                # miss: once more, after cleaning up what the failed start left.
                if attempt or "timed out during startup" not in str(e):
                    raise
                print(f"ocean_nav.distributed: {e} Trying once more.", file=sys.stderr, flush=True)
                ray.shutdown()
    finally:
        watchdog.cancel()
    return ray


def _tasks(ray):
    """The Ray task: [`_command_runner`]'s function, one CPU each, never retried."""
    return ray.remote(num_cpus=1, max_retries=0)(_command_runner())


def _command_runner():
    """The body of a task, defined inside a function so that it travels to Ray's workers by
    value (it needs only the standard library there, not this package); the benchmark's
    baseline without Ray calls the same function in threads of the driver."""

    def run_command(argv, cwd, env, outputs, input_names, deadline, *input_blobs):
        """Runs ``argv`` in a private directory holding the input blobs and returns
        ``(outputs by name or None, wall s, CPU s of the command, error or None)``. ``deadline``
        (``time.time()``, or None) bounds the command: past it the command is killed."""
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
            # The command's output goes to files, not pipes: a killed command's children
            # cannot keep this task waiting for the end of a pipe.
            with open(_os.path.join(work, ".stderr"), "wb") as err:
                child = _subprocess.Popen(
                    argv, cwd=cwd if _os.path.isdir(cwd) else work, env=full_env, stdin=_subprocess.DEVNULL, stdout=err, stderr=err
                )

                def reap(options):
                    """The child's exit and its own CPU time (wait4: not every child of this
                    process, which in the benchmark's baseline runs several at once)."""
                    pid, status, usage = _os.wait4(child.pid, options)
                    if pid == 0:
                        return None
                    child.returncode = _os.waitstatus_to_exitcode(status)
                    return usage.ru_utime + usage.ru_stime

                if deadline is None:
                    cpu_s = reap(0)
                else:
                    while (cpu_s := reap(_os.WNOHANG)) is None and _time.time() < deadline:
                        _time.sleep(0.1)
                    if cpu_s is None:
                        child.kill()
                        cpu_s = reap(0)
                        return None, _time.monotonic() - started, cpu_s, f"did not finish in time (killed after {_time.monotonic() - started:.0f} s)"
            elapsed = _time.monotonic() - started
            if child.returncode != 0:
                with open(_os.path.join(work, ".stderr"), "rb") as f:
                    tail = f.read()[-4000:].decode(errors="replace")
                return None, elapsed, cpu_s, f"{' '.join(argv)} exited with {child.returncode}:\n{tail}"
            result = {}
            for name in outputs:
                with open(_os.path.join(work, name), "rb") as f:
                    result[name] = f.read()
            return result, elapsed, cpu_s, None
        finally:
            _shutil.rmtree(work, ignore_errors=True)

    return run_command


def _ray_cpu_s() -> Optional[float]:
    """CPU seconds used so far by this node's Ray processes (GCS, raylet, agents, workers;
    not the commands the tasks run, nor this driver), or None without psutil."""
    try:
        import psutil
    except ImportError:
        return None
    me, total = os.getpid(), 0.0
    for p in psutil.process_iter(["pid", "name", "cmdline"]):
        try:
            cmd = p.info["cmdline"] or []
            name = p.info["name"] or ""
            ray_process = name.startswith("ray::") or (cmd and cmd[0].startswith("ray::")) or any(f"{os.sep}ray{os.sep}" in a for a in cmd[:3])
            if p.pid != me and ray_process:
                t = p.cpu_times()
                total += t.user + t.system
        except (psutil.Error, OSError):
            continue
    return total


def _self_cpu_s() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _run_tasks(ray, run_command, calls, limit: int, deadline: Optional[float] = None):
    """Runs ``calls`` (argument tuples of ``run_command``) with at most ``limit`` in flight,
    the next one submitted as soon as one finishes, and returns their results in call order.
    With ``deadline`` (``time.time()``), tasks still unfinished then are cancelled and reported
    as timed out."""
    results: List[Optional[tuple]] = [None] * len(calls)
    pending: Dict[object, int] = {}
    following = 0
    while following < len(calls) or pending:
        while following < len(calls) and len(pending) < limit:
            pending[run_command.remote(*calls[following])] = following
            following += 1
        wait_s = None if deadline is None else max(0.0, deadline - time.time()) + 5.0
        ready, _ = ray.wait(list(pending), num_returns=1, timeout=wait_s)
        if not ready:
            for ref, k in pending.items():
                ray.cancel(ref, force=True)
                results[k] = (None, 0.0, 0.0, "did not finish in time (cancelled)")
            for k in range(following, len(calls)):
                results[k] = (None, 0.0, 0.0, "not started in time")
            break
        for ref in ready:
            k = pending.pop(ref)
            try:
                results[k] = ray.get(ref)
            except Exception as e:  # the worker died (out of memory, a node lost): named with its call
                results[k] = (None, 0.0, 0.0, f"{type(e).__name__}: {e}")
    return results


def _run_local(calls, limit: int):
    """[`_run_tasks`] without Ray: the same calls of the task body as local processes, at most
    ``limit`` at a time, each started as soon as one finishes; results in call order."""
    from concurrent.futures import ThreadPoolExecutor

    run_command = _command_runner()
    with ThreadPoolExecutor(max_workers=max(1, limit)) as pool:
        return list(pool.map(lambda call: run_command(*call), calls))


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


def sharded_eval(
    eval_args: Sequence[str],
    *,
    address: Optional[str] = None,
    workers: Optional[int] = None,
    shards: Optional[int] = None,
    bin_dir: Optional[str] = None,
    keep_shards: Optional[str] = None,
    connected=None,
    without_ray: bool = False,
    quiet: bool = False,
    stdout=None,
) -> dict:
    """Runs ``ocean-nav eval <eval_args>`` as shards on Ray and merges them into the outputs the
    single run writes; returns the timings (s) and counts. The merge's stdout (the tables) is
    passed through.

    At most ``workers`` shards run at once (default: every CPU of the cluster), each submitted
    as soon as one finishes. ``connected``: an already initialised ``ray`` module to use (and
    leave running) instead of starting or joining one. ``without_ray``: the same shards as
    local processes of this machine (``workers`` at a time, default its cores), no Ray at all:
    the benchmark's baseline."""
    binary = find_binary("ocean-nav", bin_dir)
    started = time.monotonic()
    cpu_started = _self_cpu_s()
    work = Path(keep_shards) if keep_shards else Path(tempfile.mkdtemp(prefix="ocean-nav-shards-"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        plan_path = work / "plan.json"
        # The plan is made while Ray starts.
        planning = subprocess.Popen([binary, "eval", *eval_args, "--shard-plan", str(plan_path)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        ray = None if without_ray else (connected or start_ray(address, workers))
        ray_ready = time.monotonic()
        try:
            _, plan_err = planning.communicate()
            if planning.returncode != 0:
                sys.stderr.write(plan_err.decode(errors="replace"))
                raise SystemExit(f"ocean_nav.distributed: ocean-nav eval --shard-plan exited with {planning.returncode}")
            units = json.loads(plan_path.read_text())["units"]
            planned = time.monotonic()
            cpus = (os.cpu_count() or 1) if ray is None else int(ray.cluster_resources().get("CPU", 1))
            slots = max(1, min(workers or cpus, cpus))
            # Shard k flies units k, k + S, k + 2S, ... (round-robin over the suites' trials, so
            # that every shard gets its share of the costly suites); more shards than slots, so
            # that a slot that finishes early takes the next one.
            stride = max(1, min(units, shards or 4 * slots))
            ranges = [(k, units, stride) for k in range(stride)]
            shard_args = _strip(eval_args, {"--threads": True, "--quiet": False})
            cwd, env = os.getcwd(), _forwarded_env()
            calls = [
                (
                    [binary, "eval", *shard_args, "--quiet", "--threads", "1", "--shard", f"{a}..{b}:{s}", "--shard-out", f"{WORK}/shard.json"],
                    cwd,
                    env,
                    ["shard.json"],
                    [],
                    None,
                )
                for a, b, s in ranges
            ]
            ray_cpu0 = None if ray is None else _ray_cpu_s()
            submitted = time.monotonic()
            results = _run_local(calls, slots) if ray is None else _run_tasks(ray, _tasks(ray), calls, slots)
            flown = time.monotonic()
            ray_cpu1 = None if ray is None else _ray_cpu_s()
            files, task_s, task_cpu_s = [], [], []
            for (a, b, s), (out, elapsed, cpu_s, error) in zip(ranges, results):
                if error:
                    raise SystemExit(f"ocean_nav.distributed: shard {a}..{b}:{s} failed: {error}")
                path = work / f"shard-{a}-{b}-{s}.json"
                path.write_bytes(out["shard.json"])
                files.append(str(path))
                task_s.append(elapsed)
                task_cpu_s.append(cpu_s)
        finally:
            if connected is None and ray is not None:
                ray.shutdown()
        shut = time.monotonic()
        done = subprocess.run([binary, "eval", *eval_args, "--merge-shards", ",".join(files)], stdout=stdout, stderr=subprocess.PIPE)
        if done.returncode != 0:
            sys.stderr.write(done.stderr.decode(errors="replace"))
            raise SystemExit(f"ocean_nav.distributed: the merge exited with {done.returncode}")
        merged = time.monotonic()
    finally:
        if not keep_shards:
            shutil.rmtree(work, ignore_errors=True)
    shards_s = flown - submitted
    timings = {
        "units": units,
        "shards": len(ranges),
        "cpus": cpus,
        "slots": slots,
        # Ray start (or join) and the plan overlap: until both are ready.
        "ray_start_s": ray_ready - started,
        "plan_s": planned - started,
        "shards_s": shards_s,
        "shard_task_s": task_s,
        "shard_task_cpu_s": task_cpu_s,
        # Slot time in the shards phase in which no task ran (imbalance at the end, scheduling).
        "idle_slot_s": max(0.0, slots * shards_s - sum(task_s)),
        "ray_shutdown_s": shut - flown,
        "merge_s": merged - shut,
        "total_s": merged - started,
        # Wall time outside the shards phase: Ray start, plan, shutdown, merge.
        "outside_tasks_s": (merged - started) - shards_s,
        "driver_cpu_s": _self_cpu_s() - cpu_started,
        "ray_cpu_s": None if ray_cpu0 is None or ray_cpu1 is None else ray_cpu1 - ray_cpu0,
    }
    if not quiet:
        print(
            f"ocean_nav.distributed: {units} trial units in {len(ranges)} shards, {slots} at a time on {cpus} Ray CPUs: "
            f"Ray start {timings['ray_start_s']:.1f} s, shards {shards_s:.1f} s (tasks {sum(task_s):.1f} s together, "
            f"{sum(task_cpu_s):.1f} s CPU), merge {timings['merge_s']:.1f} s, total {timings['total_s']:.1f} s",
            file=sys.stderr,
        )
    return timings


def _watch_trainer() -> None:
    """Ends this process (and the local Ray it started, which shares its fate) once the trainer
    named by ``OCEAN_NAV_TRAINER_PID`` is gone, even while tasks run: the trainer starts its
    runner in a process group of its own, so a Ctrl-C of the trainer does not reach it."""
    try:
        pid = int(os.environ.get("OCEAN_NAV_TRAINER_PID", ""))
    except ValueError:
        return

    def watch():
        while True:
            time.sleep(1.0)
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                os._exit(4)
            except PermissionError:
                pass

    threading.Thread(target=watch, name="trainer-watch", daemon=True).start()


def episode_runner(*, address: Optional[str] = None, workers: Optional[int] = None, bin_dir: Optional[str] = None) -> None:
    """Serves the trainer's episode jobs (module docs) until its stdin closes. A request's
    ``timeout_s`` bounds the whole batch: ranges still unfinished then are stopped and the
    answer names them."""
    # The protocol owns the original stdout; anything else written to fd 1 (Ray, children) goes
    # to stderr.
    protocol = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    _watch_trainer()
    binary = find_binary("ocean-nav-train", bin_dir)
    ray = start_ray(address, workers)
    try:
        cpus = int(ray.cluster_resources().get("CPU", 1))
        slots = max(1, min(workers or cpus, cpus))
        run_command = _tasks(ray)
        cwd, env = os.getcwd(), _forwarded_env()
        for line in sys.stdin:
            if not line.strip():
                continue
            try:
                request = json.loads(line)
                job = Path(request["job"]).read_bytes()
                count = int(request["count"])
                timeout_s = request.get("timeout_s")
                deadline = None if timeout_s is None else time.time() + float(timeout_s)
                header = json.loads(job)
                what = f"{header.get('kind')} episodes of round {header.get('round')}"
                job_ref = ray.put(job)
                # One task per episode up to twice the CPUs, so that uneven episodes balance.
                ranges = split_range(count, 2 * slots) if count else []
                calls = [
                    (
                        [binary, "episodes", "--job", f"{WORK}/job.json", "--range", f"{a}..{b}", "--out", f"{WORK}/out.jsonl"],
                        cwd,
                        env,
                        ["out.jsonl"],
                        ["job.json"],
                        deadline,
                        job_ref,
                    )
                    for a, b in ranges
                ]
                results = _run_tasks(ray, run_command, calls, len(calls), deadline)
                failed = [(a, b, error) for (a, b), (_, _, _, error) in zip(ranges, results) if error]
                if failed:
                    late = [f"{a}..{b}" for a, b, e in failed if "in time" in e]
                    if late:
                        raise TimeoutError(f"{what}: episodes {', '.join(late)} (of 0..{count}) did not finish within {float(timeout_s):g} s")
                    a, b, error = failed[0]
                    raise RuntimeError(f"{what}: episodes {a}..{b}: {error}")
                with open(request["out"], "wb") as out:
                    for result in results:
                        out.write(result[0]["out.jsonl"])
                protocol.write(json.dumps({"ok": True}) + "\n")
            except Exception as e:  # reported to the trainer, which fails the round with it
                protocol.write(json.dumps({"ok": False, "error": f"{type(e).__name__}: {e}"}) + "\n")
    finally:
        ray.shutdown()


def _tree(path: Path) -> Dict[str, bytes]:
    return {p.relative_to(path).as_posix(): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


def _settle(ray, cpus: int, limit_s: float = 60.0) -> float:
    """Readies a fresh Ray for measuring: one no-op task per CPU (its workers started, the task
    exported), then waits until Ray's own processes use under 5 % of a core (its agents and
    workers go on starting after ``ray.init`` returns), at most ``limit_s``. Returns the wait."""
    started = time.monotonic()
    run_command = _tasks(ray)
    _run_tasks(ray, run_command, [([sys.executable, "-c", "pass"], os.getcwd(), {}, [], [], None)] * cpus, cpus)
    before = _ray_cpu_s()
    while before is not None and time.monotonic() - started < limit_s:
        time.sleep(2.0)
        now = _ray_cpu_s()
        if now is None or now - before < 0.1:
            break
        before = now
    return time.monotonic() - started


def benchmark(
    eval_args: Sequence[str],
    out: str,
    *,
    workers: Sequence[int] = (1, 2),
    repeat: int = 1,
    shards: Optional[int] = None,
    fresh_ray: bool = False,
    without_ray: bool = False,
    bin_dir: Optional[str] = None,
) -> dict:
    """The same sharded evaluation with each number of ``workers`` (shards at a time), on one
    local Ray started once with ``max(workers)`` CPUs (``fresh_ray``: a Ray start in each run,
    counted in its time), ``repeat`` times in turn; the same shards (``shards``, default 4 per
    CPU) in every run. Prints the times, the ratio of the first to the last worker count, the
    time outside the tasks and the CPU accounting; checks that every run wrote the same files.

    ``without_ray``: then, after Ray is shut down, the same runs once more as plain local
    processes (the same shard commands, slots and merge, no Ray process on the machine): what
    the machine itself gives, so that the table separates Ray's cost from the cores' own
    slowdown when both are busy."""
    out_dir = Path(out)
    shutil.rmtree(out_dir, ignore_errors=True)
    out_dir.mkdir(parents=True)
    most = max(workers)
    shards = shards or 4 * most
    started = time.monotonic()
    ray = None if fresh_ray else start_ray(None, most)
    ray_start_s = time.monotonic() - started
    settle_s = _settle(ray, most) if ray is not None else 0.0
    def run_each(prefix: str, label: str, **how) -> Dict[int, List[dict]]:
        """Every worker count ``repeat`` times in turn, with ``sharded_eval``'s ``how``; the
        outputs go to ``eval-{prefix}{w}[-r]`` (all compared below)."""
        results: Dict[int, List[dict]] = {w: [] for w in workers}
        for r in range(repeat):
            for w in workers:
                name = f"eval-{prefix}{w}" if r == 0 else f"eval-{prefix}{w}-{r}"
                with open(out_dir / f"stdout-{prefix}{w}.txt", "wb") as stdout:
                    t = sharded_eval([*eval_args, "--out", str(out_dir / name)], workers=w, shards=shards, bin_dir=bin_dir, quiet=True, stdout=stdout, **how)
                results[w].append(t)
                print(
                    f"run {r + 1}/{repeat}, {w} {label}: total {t['total_s']:.1f} s, shards {t['shards_s']:.1f} s, "
                    f"tasks {sum(t['shard_task_s']):.1f} s ({sum(t['shard_task_cpu_s']):.1f} s CPU)",
                    file=sys.stderr,
                    flush=True,
                )
        return results

    try:
        runs = run_each("", "worker(s)", connected=ray)
    finally:
        if ray is not None:
            ray.shutdown()
    local = run_each("local-", "local process(es), no Ray", without_ray=True) if without_ray else {w: [] for w in workers}
    reference = _tree(out_dir / f"eval-{workers[0]}")
    same = all(_tree(d) == reference for d in sorted(out_dir.glob("eval-*")))

    def best(w, of=None):  # the fastest of the repeats (the least disturbed by other load)
        return min((of or runs)[w], key=lambda t: t["total_s"])

    first, last = best(workers[0]), best(workers[-1])
    print(
        f"sharded ocean-nav eval {' '.join(eval_args)}: {first['units']} trial units in {first['shards']} shards; "
        f"{'one Ray start per run' if fresh_ray else f'one local Ray with {most} CPUs started once ({ray_start_s:.1f} s, then {settle_s:.1f} s until its processes were idle; not in the times)'}; "
        f"best of {repeat}; outputs of all runs {'identical' if same else 'DIFFERENT'}"
    )
    print("| workers | total s | shards s | outside tasks s | of it Ray start s | merge s | idle slot s | task s | task CPU s | Ray processes CPU s | driver CPU s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for w in workers:
        t = best(w)
        ray_cpu = "-" if t["ray_cpu_s"] is None else f"{t['ray_cpu_s']:.1f}"
        print(
            f"| {w} | {t['total_s']:.1f} | {t['shards_s']:.1f} | {t['outside_tasks_s']:.1f} | {t['ray_start_s']:.1f} | {t['merge_s']:.1f} | "
            f"{t['idle_slot_s']:.1f} | {sum(t['shard_task_s']):.1f} | {sum(t['shard_task_cpu_s']):.1f} | {ray_cpu} | {t['driver_cpu_s']:.1f} |"
        )
    ratio = first["total_s"] / last["total_s"]
    print(
        f"ratio {workers[0]} worker(s) / {workers[-1]} workers: total {ratio:.2f}x, shards phase {first['shards_s'] / last['shards_s']:.2f}x; "
        f"task CPU {sum(last['shard_task_cpu_s']) / max(1e-9, sum(first['shard_task_cpu_s'])):.3f} and task wall "
        f"{sum(last['shard_task_s']) / max(1e-9, sum(first['shard_task_s'])):.3f} times the {workers[0]}-worker run's"
    )
    summary = {"ray_start_s": ray_start_s, "settle_s": settle_s, "shards": shards, "identical": same, "ratio": ratio, "runs": {str(w): runs[w] for w in workers}}
    if without_ray:
        print(f"without Ray (the same shards as local processes, Ray shut down; best of {repeat}):")
        print("| processes at a time | total s | shards s | merge s | idle slot s | task s | task CPU s | with Ray / without |")
        print("|---|---|---|---|---|---|---|---|")
        for w in workers:
            t = best(w, local)
            print(
                f"| {w} | {t['total_s']:.1f} | {t['shards_s']:.1f} | {t['merge_s']:.1f} | {t['idle_slot_s']:.1f} | {sum(t['shard_task_s']):.1f} | "
                f"{sum(t['shard_task_cpu_s']):.1f} | {best(w)['total_s'] / t['total_s']:.3f} |"
            )
        lf, ll = best(workers[0], local), best(workers[-1], local)
        local_ratio = lf["total_s"] / ll["total_s"]
        print(
            f"ratio without Ray {workers[0]} / {workers[-1]}: total {local_ratio:.2f}x, shards phase {lf['shards_s'] / ll['shards_s']:.2f}x; "
            f"task CPU {sum(ll['shard_task_cpu_s']) / max(1e-9, sum(lf['shard_task_cpu_s'])):.3f} times the {workers[0]}-process run's"
        )
        summary["without_ray"] = {"ratio": local_ratio, "runs": {str(w): local[w] for w in workers}}
    (out_dir / "timings.json").write_text(json.dumps(summary, indent=1))
    if not same:
        raise SystemExit("ocean_nav.distributed bench: the runs wrote different files")
    return summary


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The command line (module docs)."""
    parser = argparse.ArgumentParser(prog="python -m ocean_nav.distributed", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p):
        p.add_argument("--ray", metavar="ADDRESS", help="Ray cluster to join (`auto`, HOST:PORT); default: start a local Ray")
        p.add_argument("--workers", type=int, help="CPUs of the local Ray; with --ray, the most tasks at once (default: this machine's cores / every CPU)")
        p.add_argument("--bin-dir", help="directory of the ocean-nav binaries (default: $OCEAN_NAV_BIN_DIR, PATH, target/release)")

    e = sub.add_parser("eval", help="a sharded `ocean-nav eval`; its arguments follow `--`")
    common(e)
    e.add_argument("--shards", type=int, help="number of trial ranges (default: 4 per Ray CPU)")
    e.add_argument("--keep-shards", metavar="DIR", help="keep the plan and shard files in DIR")
    e.add_argument("--timings", metavar="FILE", help="write the driver's timings as JSON")
    e.add_argument("eval_args", nargs=argparse.REMAINDER, help="-- then the arguments of `ocean-nav eval`")
    r = sub.add_parser("episode-runner", help="serve `ocean-nav-train train --episode-runner` jobs on stdin/stdout")
    common(r)
    bp = sub.add_parser("bench", help="the same sharded evaluation with 1 and 2 workers on one local Ray: times and ratio")
    bp.add_argument("--workers", default="1,2", help="worker counts to compare, comma-separated (default 1,2)")
    bp.add_argument("--repeat", type=int, default=1, help="runs of each worker count, in turn; the fastest counts (default 1)")
    bp.add_argument("--shards", type=int, help="shards of every run (default: 4 per CPU of the largest worker count)")
    bp.add_argument("--fresh-ray", action="store_true", help="start a local Ray in each run (counted in its time)")
    bp.add_argument("--without-ray", action="store_true", help="then the same runs as local processes without Ray (the machine's own ratio)")
    bp.add_argument("--out", default="out/bench-ray", help="directory of the runs' outputs and timings.json")
    bp.add_argument("--bin-dir", help="directory of the ocean-nav binaries")
    bp.add_argument("eval_args", nargs=argparse.REMAINDER, help="-- then the arguments of `ocean-nav eval` (not --out)")
    args = parser.parse_args(argv)
    if args.command == "bench":
        try:
            counts = [int(w) for w in args.workers.split(",")]
        except ValueError:
            parser.error(f"--workers {args.workers}: expected counts like 1,2")
        if not counts or min(counts) < 1 or args.repeat < 1:
            parser.error("--workers counts and --repeat must be at least 1")
        eval_args = list(args.eval_args)
        if eval_args[:1] == ["--"]:
            eval_args = eval_args[1:]
        if any(a.split("=", 1)[0] == "--out" for a in eval_args):
            parser.error("bench sets --out itself (use bench --out DIR)")
        benchmark(eval_args, args.out, workers=counts, repeat=args.repeat, shards=args.shards, fresh_ray=args.fresh_ray, without_ray=args.without_ray, bin_dir=args.bin_dir)
        return 0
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
