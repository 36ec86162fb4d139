"""vild.train runs the CLI's code path: for the same arguments and seed it writes the run directory `vild train`
writes, with the same progress.csv columns and numbers (all but the wall-clock ones), and reports progress."""
import csv
import json
import os
import subprocess

import pytest

import vild

TIME_COLUMNS = {"time/fps", "time/time_elapsed"}


def rows(run):
    with open(os.path.join(run, "progress.csv")) as f:
        r = list(csv.DictReader(f))
    return [{k: v for k, v in row.items() if k not in TIME_COLUMNS} for row in r]


def test_train_writes_the_run_directory_the_cli_writes(tmp_path, source_dir, vild_bin):
    demos = os.path.join(source_dir, "datasets", "Pendulum-v0_gaussian.h5")
    args = ["--set", "eval_every=1000", "min_batch_steps=1000", "eval_episodes=2"]
    cli = tmp_path / "cli"
    subprocess.run([vild_bin, "train", "--algo", "vild", "--rl", "trpo", "--env", "Pendulum-v0", "--demos", demos,
                    "--steps", "3000", "--seed", "3", "--out", str(cli), "--quiet-ranking"] + args, check=True,
                   capture_output=True, cwd=source_dir)
    seen = []
    report = vild.train("vild", "Pendulum-v0", demos=demos, rl="trpo", steps=3000, seed=3, out=tmp_path / "py",
                        eval_every=1000, min_batch_steps=1000, eval_episodes=2,
                        progress=lambda p: seen.append(p["steps"]))
    py = tmp_path / "py"
    assert report["run_dir"] == str(py) and report["total_timesteps"] == 3000

    def files(d):  # the TensorBoard file's name holds the time and the pid
        return sorted("events.out.tfevents" if f.startswith("events.out.tfevents.") else f for f in os.listdir(d))
    assert files(py) == files(cli)
    assert rows(py) == rows(cli)
    with open(cli / "report.json") as f:
        want = json.load(f)
    assert report["last100_eval_return"] == want["last100_eval_return"]
    assert [d["c_mean"] for d in report["demonstrator_quality"]["demonstrators"]] == \
        [d["c_mean"] for d in want["demonstrator_quality"]["demonstrators"]]
    assert seen and seen[-1] == 3000


def test_bad_config_key_raises_value_error_naming_it(tmp_path, source_dir):
    demos = os.path.join(source_dir, "datasets", "Pendulum-v0_gaussian.h5")
    with pytest.raises(ValueError, match="no_such_key"):
        vild.train("gail", "Pendulum-v0", demos=demos, steps=100, out=tmp_path / "r", no_such_key=1)


def test_resume_continues_the_run_to_the_new_budget(tmp_path, source_dir):
    demos = os.path.join(source_dir, "datasets", "Pendulum-v0_gaussian.h5")
    out = tmp_path / "r"
    vild.train("gail", "Pendulum-v0", demos=demos, steps=2000, out=out, eval_every=1000, min_batch_steps=1000,
               eval_episodes=1)
    report = vild.train(None, None, resume=out, steps=3000)
    assert report["total_timesteps"] == 3000
    steps = [r["time/total_timesteps"] for r in rows(out)]
    assert steps == ["0", "1000", "2000", "3000"]
