"""run + report + load_agent on a short CT8 run: the CLI's outputs, the report as data, a
reloaded agent acting per task, bad input, and a clean Ctrl-C stop followed by resume."""

import contextlib
import io
import json
import os
import pickle
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import neuromod

SHORT = {"eval_interval": 1, "eval_episodes": 2}


@pytest.fixture(scope="module")
def ct8_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ct8") / "run"
    result = neuromod.run("ct8", methods=["mask-blc"], seeds=2, steps_per_task=512,
                          overrides=SHORT, threads=1, out=out)
    return out, result


def test_run_writes_the_cli_run_directory(ct8_run, cli, tmp_path):
    out, result = ct8_run
    assert [(r["method"], r["seed"], r["status"]) for r in result["runs"]] == [
        ("mask-blc", 0, "completed"), ("mask-blc", 1, "completed")]
    for f in ("experiment.yaml", "report.md", "mask-blc/seed0/summary.json",
              "mask-blc/seed0/eval.csv", "mask-blc/seed0/checkpoint/state.json"):
        assert (out / f).exists(), f
    # The same options through the CLI give byte-identical curves (same run flow, same seed).
    cli_out = tmp_path / "cli"
    subprocess.run([cli, "run", "ct8", "--method", "mask-blc", "--seed", "0",
                    "--steps-per-task", "512", "--set", "eval_interval=1", "--set",
                    "eval_episodes=2", "--threads", "1", "--quiet", "--out", str(cli_out)],
                   check=True, capture_output=True)
    for f in ("eval.csv", "train.csv"):
        assert (cli_out / "mask-blc/seed0" / f).read_bytes() == (out / "mask-blc/seed0" / f).read_bytes()


def test_report_as_data(ct8_run):
    out, _ = ct8_run
    rep = neuromod.report(out, plots=True)
    assert rep["markdown"] == (out / "report.md").read_text()
    assert rep["plots"] and all(os.path.exists(p) for p in rep["plots"])
    table = rep["tables"][0]
    row = next(r for r in table["rows"] if r["Method"] == "mask-blc")
    totals = [s["total_eval"] for s in rep["summaries"]["mask-blc"]]
    assert len(totals) == 2
    # The table's mean is the mean of the seeds' summary figures (printed to one decimal).
    assert row["Total Eval"]["mean"] == pytest.approx(np.mean(totals), abs=0.051)
    assert row["Thesis Total Eval"] == {"mean": 717.3, "ci": 2.9}


def test_load_agent_acts_per_task(ct8_run):
    out, _ = ct8_run
    agent = neuromod.load_agent(out / "mask-blc" / "seed0")
    assert agent.method == "mask-blc" and len(agent.task_names) == 8
    assert agent.completed_tasks == 8
    env = neuromod.make("ctgraph", config="ctgraph/d3_imgseed1_pomdp_wait.yaml")
    obs, _ = env.reset(seed=0)
    batch = [obs]
    for a in env.describe()["optimal_actions"][:4]:
        batch.append(env.step(a)[0])
    batch = np.stack(batch)
    probs_by_task = []
    for task in range(8):
        actions = agent.act(batch, task=task)
        assert actions.dtype == np.int64 and actions.shape == (len(batch),)
        for i, o in enumerate(batch):
            p = agent.action_probabilities(o, task=task)
            assert p.dtype == np.float32 and p.shape == (3,)
            assert p.sum() == pytest.approx(1.0, abs=1e-5)
            assert agent.act(o, task=task) == int(actions[i]) == int(np.argmax(p))
            probs_by_task.append(p)
    # Each task has its own mask: the policies differ between tasks.
    assert not all(np.allclose(probs_by_task[0], p) for p in probs_by_task[5::5])
    sampled = agent.act(np.repeat(obs[None], 64, 0), task=2, greedy=False)
    assert set(np.unique(sampled)) <= {0, 1, 2}
    with pytest.raises(ValueError, match="outside the curriculum's 8 tasks"):
        agent.act(obs, task=8)
    with pytest.raises(ValueError, match="shape"):
        agent.act(np.zeros((5, 5), np.uint8))
    with pytest.raises(TypeError, match="cannot be read"):
        agent.act(np.zeros((12, 12), np.float32))


def test_agent_needs_a_task_and_pickles(ct8_run):
    out, _ = ct8_run
    agent = neuromod.load_agent(out / "mask-blc" / "seed0")
    obs, _ = neuromod.make("ctgraph", config="ctgraph/d3_imgseed1_pomdp_wait.yaml").reset(seed=0)
    with pytest.raises(ValueError, match="trained on 8 tasks; say which one with task="):
        agent.act(obs)
    with pytest.raises(ValueError, match="task="):
        agent.action_probabilities(obs)
    with pytest.raises(TypeError, match="integer"):
        agent.act(obs, task=1.0)
    clone = pickle.loads(pickle.dumps(agent))
    assert clone.method == agent.method and clone.task_names == agent.task_names
    assert clone.completed_tasks == agent.completed_tasks
    for task in range(8):
        assert np.array_equal(clone.action_probabilities(obs, task=task),
                              agent.action_probabilities(obs, task=task))


TWO_TASKS = {"tasks": [{"env": "ctgraph", "set": {"goal": g}, "label": g} for g in range(2)],
             "label_dim": 2, "analysis_task": -1, "eval_interval": 1, "eval_episodes": 2}


def test_quiet_run_prints_nothing_from_cpp(capfd, tmp_path):
    result = neuromod.run("ct8", methods=["ppo"], seed=0, steps_per_task=512, threads=1,
                          overrides=TWO_TASKS, out=tmp_path / "quiet")
    captured = capfd.readouterr()  # the process's file descriptors 1 and 2
    assert captured.out == "" and captured.err == ""
    assert result["runs"][0]["status"] == "completed"
    # The report the CLI prints: report.md, then the list of figures.
    assert result["output"].startswith((tmp_path / "quiet" / "report.md").read_text().rstrip())
    assert "| ppo |" in result["output"]


def test_loud_run_goes_through_python_streams_and_the_progress_callback(capfd, tmp_path):
    lines = []
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        result = neuromod.run("ct8", methods=["ppo"], seed=0, steps_per_task=512, threads=1,
                              overrides=TWO_TASKS, out=tmp_path / "loud", quiet=False,
                              progress=lines.append)
    captured = capfd.readouterr()
    assert captured.out == "" and captured.err == ""  # nothing bypassed Python's streams
    assert stdout.getvalue() == result["output"] and "| ppo |" in stdout.getvalue()
    assert lines and lines[-1]["final"] and lines[-1]["fraction"] == pytest.approx(1.0)
    assert {"label", "done", "total", "status", "elapsed", "eta"} <= set(lines[0])
    # Without a callback, quiet=False writes plain progress lines to sys.stderr.
    stderr = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(stderr):
        neuromod.run("ct8", methods=["ppo"], seed=0, steps_per_task=512, threads=1,
                     overrides=TWO_TASKS, out=tmp_path / "loud2", quiet=False)
    assert "100.0%" in stderr.getvalue()
    assert capfd.readouterr().err == ""

    def broken(line):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        neuromod.run("ct8", methods=["ppo"], seed=0, steps_per_task=512, threads=1,
                     overrides=TWO_TASKS, out=tmp_path / "broken", progress=broken)


def test_bad_input_raises_before_anything_is_written(tmp_path, ct8_run):
    out, _ = ct8_run
    with pytest.raises(ValueError, match="unknown experiment 'ct9'"):
        neuromod.run("ct9", out=tmp_path / "a")
    with pytest.raises(ValueError, match="unknown method 'mask-xyz'"):
        neuromod.run("ct8", methods=["mask-xyz"], out=tmp_path / "b")
    with pytest.raises(ValueError, match="eval_intervall"):
        neuromod.run("ct8", overrides={"eval_intervall": 1}, out=tmp_path / "c")
    with pytest.raises(ValueError, match="--iterations does not apply"):
        neuromod.run("ct8", iterations=3, out=tmp_path / "d")
    with pytest.raises(ValueError, match="seeds"):
        neuromod.run("ct8", seeds=0, out=tmp_path / "e")
    assert not any((tmp_path / d).exists() for d in "abcde")
    with pytest.raises(ValueError, match="not empty|non-empty|--resume"):
        neuromod.run("ct8", methods=["mask-blc"], steps_per_task=512, out=out)
    with pytest.raises(ValueError, match="not a curriculum run directory"):
        neuromod.load_agent(tmp_path)
    with pytest.raises(ValueError, match="no experiment.yaml"):
        neuromod.report(tmp_path)


def test_ctrl_c_stops_cleanly_and_resume_finishes(tmp_path):
    out = tmp_path / "stop"
    checkpoint = out / "ppo" / "seed0" / "checkpoint"

    def interrupt_after_first_task():
        deadline = time.time() + 60
        while not checkpoint.exists() and time.time() < deadline:
            time.sleep(0.01)
        os.kill(os.getpid(), signal.SIGINT)

    options = dict(methods=["ppo"], seed=0, steps_per_task=2048, threads=1,
                   overrides={"tasks": [{"env": "ctgraph", "set": {"goal": g}, "label": g}
                                        for g in range(2)], "label_dim": 2,
                              "analysis_task": -1, "eval_interval": 2}, out=out)
    threading.Thread(target=interrupt_after_first_task, daemon=True).start()
    with pytest.raises(KeyboardInterrupt, match="resume=True"):
        neuromod.run("ct8", **options)
    status = json.loads((out / "ppo" / "seed0" / "status.json").read_text())
    assert status["status"] == "interrupted"
    # Python's own Ctrl-C handling is back.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    result = neuromod.run("ct8", resume=True, **options)
    assert result["runs"][0]["status"] == "completed"
    summary = json.loads((out / "ppo" / "seed0" / "summary.json").read_text())
    assert summary["env_steps"] == 2 * 2048
