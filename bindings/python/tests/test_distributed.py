"""ocean_nav.distributed on a local Ray with 2 workers: a sharded evaluation writes exactly the
files of the single run (tables, JSON, CSV, trajectories, GeoJSON, pictures: byte for byte), and
training episodes flown by Ray workers give the same model and replay as a local run, with 1 and
2 workers. Each Ray start is bounded (the driver's own watchdog and the subprocess timeouts)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ocean_nav import distributed

ROOT = Path(__file__).resolve().parents[3]
TIMEOUT_S = 300


def _binary(name):
    try:
        return distributed.find_binary(name)
    except FileNotFoundError as e:
        pytest.skip(str(e))


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "bindings" / "python"), env.get("PYTHONPATH", "")])
    return env


def _tree(path: Path):
    return {p.relative_to(path).as_posix(): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


def test_ranges_and_argument_stripping():
    assert distributed.split_range(7, 3) == [(0, 3), (3, 5), (5, 7)]
    assert distributed.split_range(2, 8) == [(0, 1), (1, 2)]
    assert distributed.split_range(5, 1) == [(0, 5)]
    stripped = distributed._strip(["--threads", "4", "--quiet", "--trials=3", "--threads=2", "--seed", "1"], {"--threads": True, "--quiet": False})
    assert stripped == ["--trials=3", "--seed", "1"]


def test_a_sharded_evaluation_is_the_single_run_bit_for_bit(tmp_path):
    pytest.importorskip("ray")
    binary = _binary("ocean-nav")
    args = [
        "--patterns", "vortex", "--trials", "2", "--real", "shelf", "--real-trials", "1",
        "--methods", "policy,time-optimal,straight", "--pictures", "1", "--seed", "11",
    ]  # fmt: skip
    single, sharded = tmp_path / "single", tmp_path / "sharded"
    done = subprocess.run([binary, "eval", "--quiet", "--threads", "2", *args, "--out", str(single)], capture_output=True, timeout=TIMEOUT_S, cwd=ROOT)
    assert done.returncode == 0, done.stderr.decode()
    timings = tmp_path / "timings.json"
    driver = [sys.executable, "-m", "ocean_nav.distributed", "eval", "--workers", "2", "--shards", "3", "--timings", str(timings)]
    done = subprocess.run([*driver, "--", *args, "--out", str(sharded)], capture_output=True, timeout=TIMEOUT_S, cwd=ROOT, env=_env())
    assert done.returncode == 0, done.stderr.decode()
    t = json.loads(timings.read_text())
    assert (t["units"], t["shards"], t["cpus"]) == (5, 3, 2)
    a, b = _tree(single), _tree(sharded)
    assert sorted(a) == sorted(b)
    assert {"tables.md", "results.json", "trials.csv", "trajectories/shelf_south/trial0.geojson", "pictures/vortex_trial0.png"} <= set(a)
    different = [name for name in a if a[name] != b[name]]
    assert not different, f"sharded outputs differ from the single run: {different}"
    # The merge printed the single run's tables.
    assert a["tables.md"].decode() in done.stdout.decode()
    # The benchmark's baseline (the same shards as local processes, no Ray) writes them too.
    local = tmp_path / "local"
    t = distributed.sharded_eval([*args, "--out", str(local)], workers=2, shards=3, without_ray=True, quiet=True, stdout=subprocess.DEVNULL)
    assert (t["units"], t["shards"], t["ray_cpu_s"]) == (5, 3, None)
    # Each shard's CPU time is its own process's (wait4), not every child of the driver's.
    assert all(0.0 < cpu <= wall * 1.05 + 0.05 for cpu, wall in zip(t["shard_task_cpu_s"], t["shard_task_s"])), t
    c = _tree(local)
    assert sorted(c) == sorted(a) and not [name for name in a if a[name] != c[name]]


def test_a_local_ray_runs_the_commands_at_the_drivers_priority():
    # Ray runs its workers at nice 15 by default, below its own processes: on 2 busy cores every
    # wake-up of theirs preempted the tasks' commands (8 % more CPU each, README).
    ray = pytest.importorskip("ray")
    distributed.start_ray(None, 1)
    try:

        @ray.remote(num_cpus=1)
        def niceness_of_a_command():
            return int(subprocess.run(["sh", "-c", "ps -o ni= -p $$"], capture_output=True, text=True, check=True).stdout)

        assert ray.get(niceness_of_a_command.remote(), timeout=TIMEOUT_S) == os.nice(0)
    finally:
        ray.shutdown()


def test_training_episodes_on_ray_do_not_depend_on_the_workers(tmp_path):
    pytest.importorskip("ray")
    binary = _binary("ocean-nav-train")
    base = [binary, "train", "--preset", "tiny", "--seed", "5", "--rounds", "1", "--quiet"]

    def train(name, runner=None):
        run_dir = tmp_path / name
        extra = ["--episode-runner", runner] if runner else []
        done = subprocess.run(
            [*base, "--output", str(run_dir / "p.onnx"), "--run-dir", str(run_dir), *extra],
            capture_output=True,
            timeout=TIMEOUT_S,
            env=_env(),
        )
        assert done.returncode == 0, done.stderr.decode()
        checkpoint = run_dir / "checkpoint"
        logs = [json.loads(line) for line in (run_dir / "train_log.jsonl").read_text().splitlines()]
        for log in logs:
            log.pop("elapsed_s")
        return (checkpoint / "params.safetensors").read_bytes(), (checkpoint / "episodes.jsonl").read_bytes(), logs

    local = train("local")
    runner = f"{sys.executable} -m ocean_nav.distributed episode-runner --workers"
    one = train("ray1", f"{runner} 1")
    two = train("ray2", f"{runner} 2")
    assert local[2][0]["guide_episodes"] == 2 and local[2][1]["policy_episodes"] == 2
    for name, run in (("1 worker", one), ("2 workers", two)):
        assert run[0] == local[0], f"weights and Adam state with {name} differ from the local run"
        assert run[1] == local[1], f"replay episodes with {name} differ from the local run"
        assert run[2] == local[2], f"round logs with {name} differ from the local run"


def _fake_binary(directory: Path, name: str, body: str) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / name
    path.write_text("#!/bin/sh\n" + body + "\n")
    path.chmod(0o755)
    return path


def _alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie, killed but not yet reaped, does not)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, IndexError):
        return False
    return state != "Z"


def test_a_hung_runner_fails_the_trainer_within_its_timeout(tmp_path):
    """A runner that takes the job and never answers: the trainer stops it (its whole process
    group) once --episode-timeout-s has passed and fails naming the batch."""
    binary = _binary("ocean-nav-train")
    pid_file = tmp_path / "runner.pid"
    runner = _fake_binary(tmp_path / "bin", "hung-runner", f'echo $$ > {pid_file}; read request; exec sleep 600')
    run_dir = tmp_path / "run"
    started = time.monotonic()
    done = subprocess.run(
        [binary, "train", "--preset", "tiny", "--seed", "5", "--rounds", "1", "--quiet", "--output", str(run_dir / "p.onnx"),
         "--run-dir", str(run_dir), "--episode-runner", str(runner), "--episode-timeout-s", "2"],
        capture_output=True, timeout=120,
    )  # fmt: skip
    elapsed = time.monotonic() - started
    err = done.stderr.decode()
    assert done.returncode != 0
    assert "no answer to job 1 (guide episodes 0..2 of round 0) within 2 s" in err, err
    assert elapsed < 60, f"the trainer took {elapsed:.0f} s to give up on a 2 s limit"
    assert not _alive(int(pid_file.read_text())), "the hung runner is still running"
    bad = subprocess.run([binary, "train", "--preset", "tiny", "--episode-runner", str(runner), "--episode-timeout-s", "0"], capture_output=True, timeout=60)
    assert bad.returncode != 0 and "--episode-timeout-s must be positive" in bad.stderr.decode()


def test_the_ray_runner_names_the_episodes_that_did_not_finish(tmp_path):
    """The Ray episode runner with a request's time limit and an `ocean-nav-train` that hangs:
    it kills the ranges at the limit and answers with an error naming them, then serves on."""
    pytest.importorskip("ray")
    fake = tmp_path / "bin"
    _fake_binary(fake, "ocean-nav-train", "exec sleep 600")
    job = tmp_path / "job.json"
    job.write_text(json.dumps({"format": "ocean-nav-episode-job/1", "kind": "policy", "round": 3}))
    log = tmp_path / "runner.err"
    runner = subprocess.Popen(
        [sys.executable, "-m", "ocean_nav.distributed", "episode-runner", "--workers", "1", "--bin-dir", str(fake)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=log.open("w"), env=_env(), text=True,
    )  # fmt: skip

    def answer_line():
        line = runner.stdout.readline()
        assert line, f"the runner ended without answering: {log.read_text()[-2000:]}"
        return json.loads(line)

    try:
        runner.stdin.write(json.dumps({"job": str(job), "count": 3, "out": str(tmp_path / "out.jsonl"), "timeout_s": 2}) + "\n")
        runner.stdin.flush()
        answer = answer_line()
        assert answer["ok"] is False
        assert answer["error"] == "TimeoutError: policy episodes of round 3: episodes 0..2, 2..3 (of 0..3) did not finish within 2 s", answer
        # The killed tasks freed the worker: a job whose binary fails is reported as such.
        _fake_binary(fake, "ocean-nav-train", "echo broken >&2; exit 7")
        runner.stdin.write(json.dumps({"job": str(job), "count": 1, "out": str(tmp_path / "out.jsonl"), "timeout_s": 60}) + "\n")
        runner.stdin.flush()
        answer = answer_line()
        assert answer["ok"] is False and "episodes 0..1" in answer["error"] and "exited with 7" in answer["error"] and "broken" in answer["error"], answer
        runner.stdin.close()
        assert runner.wait(timeout=TIMEOUT_S) == 0
    finally:
        if runner.poll() is None:
            runner.kill()
            runner.wait()
