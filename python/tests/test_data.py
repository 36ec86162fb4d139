"""Datasets from Python: the shipped file loads with its demonstrator table; a Python -> file -> C++ -> Python round
trip is lossless; bad arrays raise ValueError naming the field; a missing file is FileNotFoundError."""
import json
import os
import subprocess

import numpy as np
import pytest

import vild


def test_shipped_pendulum_set_has_10_demonstrators_and_their_noise(source_dir):
    d = vild.data.load(os.path.join(source_dir, "datasets", "Pendulum-v0_gaussian.h5"))
    assert d["env_id"] == "Pendulum-v0"
    assert len(d["demonstrators"]) == 10
    assert d["demonstrators"][0]["noise_level"] == pytest.approx(0.01)
    n = d["observations"].shape[0]
    assert d["observations"].shape == (n, 3) and d["actions"].shape == (n, 1)
    assert d["demonstrator"].shape == (n,) and set(np.unique(d["demonstrator"])) == set(range(10))


def small_dataset(rng):
    # two demonstrators, three episodes (lengths 4, 3, 5), Pendulum's dims
    episode = np.repeat([0, 1, 2], [4, 3, 5])
    demonstrator = np.repeat([0, 0, 1], [4, 3, 5])
    n = len(episode)
    last = np.r_[episode[1:] != episode[:-1], True]
    return dict(env_id="Pendulum-v0",
                observations=rng.normal(size=(n, 3)).astype(np.float32),
                actions=rng.normal(size=(n, 1)).astype(np.float32),
                next_observations=rng.normal(size=(n, 3)).astype(np.float32),
                rewards=rng.normal(size=n),
                demonstrator=demonstrator.astype(np.int32), episode=episode.astype(np.int32),
                terminated=np.zeros(n, bool), truncated=last,
                demonstrators=[{"name": "good", "noise_type": "gaussian", "noise_level": 0.01},
                               {"name": "bad", "noise_type": "gaussian", "noise_level": 1.0}])


def test_round_trip_through_a_file_and_the_cpp_reader_is_lossless(tmp_path, vild_bin):
    d = small_dataset(np.random.default_rng(0))
    path = tmp_path / "mine.h5"
    vild.data.save(path, **d)
    info = json.loads(subprocess.run([vild_bin, "data", "info", str(path), "--json"], check=True,
                                     capture_output=True, text=True).stdout)
    assert (info["env_id"], info["transitions"], info["episodes"]) == ("Pendulum-v0", 12, 3)
    assert [(k["name"], k["pairs"]) for k in info["demonstrators"]] == [("good", 7), ("bad", 5)]
    back = vild.data.load(path)
    for key in ("observations", "actions", "next_observations", "rewards", "demonstrator", "episode", "truncated",
                "terminated"):
        assert np.array_equal(back[key], d[key]), key
    assert back["step"].tolist() == [0, 1, 2, 3, 0, 1, 2, 0, 1, 2, 3, 4]
    assert [k["name"] for k in back["demonstrators"]] == ["good", "bad"]
    assert back["demonstrators"][1]["noise_level"] == 1.0


def test_nan_observation_raises_value_error_naming_field_and_row(tmp_path):
    d = small_dataset(np.random.default_rng(1))
    d["observations"][5, 1] = np.nan
    with pytest.raises(ValueError, match=r"observations.*5"):
        vild.data.save(tmp_path / "bad.h5", **d)
    assert not (tmp_path / "bad.h5").exists()


def test_wrong_shape_raises_value_error_naming_the_field(tmp_path):
    d = small_dataset(np.random.default_rng(2))
    d["actions"] = d["actions"][:-1]
    with pytest.raises(ValueError, match="actions: expected shape"):
        vild.data.save(tmp_path / "bad.h5", **d)


def test_missing_file_raises_file_not_found_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing.h5"):
        vild.data.load(tmp_path / "nothing.h5")


def test_damaged_file_raises_value_error(tmp_path):
    p = tmp_path / "junk.h5"
    p.write_bytes(b"not an hdf5 file at all" * 10)
    with pytest.raises(ValueError, match="junk.h5"):
        vild.data.load(p)


def test_csv_import_from_python_keeps_every_row_and_names_demonstrators(tmp_path):
    lines = ["demonstrator,episode,obs_0,obs_1,obs_2,act_0,reward,truncated"]
    for k, ep, n in [(5, 0, 3), (7, 1, 2)]:
        for t in range(n):
            lines.append(f"{k},{ep},{t},{t + 0.5},{-t},{0.1 * t},{-1.0},{1 if t == n - 1 else 0}")
    src = tmp_path / "demos.csv"
    src.write_text("\n".join(lines) + "\n")
    d = vild.data.import_file("csv", "Pendulum-v0", src, out=tmp_path / "demos.h5")
    assert d["observations"].shape == (5, 3) and d["demonstrator"].tolist() == [0, 0, 0, 1, 1]
    assert [k["name"] for k in d["demonstrators"]] == ["demonstrator_5", "demonstrator_7"]
    assert d["truncated"].tolist() == [False, False, True, False, True]
    assert np.array_equal(vild.data.load(tmp_path / "demos.h5")["actions"], d["actions"])


def test_import_errors_name_the_file_line_and_column(tmp_path):
    src = tmp_path / "bad.csv"
    src.write_text("demonstrator,episode,obs_0,obs_1,obs_2,act_0\n0,0,1,nan,2,0\n")
    with pytest.raises(ValueError, match=r"bad.csv: line 2.*obs_1"):
        vild.data.import_file("csv", "Pendulum-v0", src)
    with pytest.raises(FileNotFoundError):
        vild.data.import_file("d4rl", "Pendulum-v0", tmp_path / "none.hdf5")
    with pytest.raises(ValueError, match="unknown format"):
        vild.data.import_file("parquet", "Pendulum-v0", src)
