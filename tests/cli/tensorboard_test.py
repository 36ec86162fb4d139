#!/usr/bin/python3
"""TensorBoard files of a real run, read by an independent reader: the record framing and both masked CRC-32Cs
checked with Debian's python3-crc32c, the Event protocol buffers decoded here from the wire format, and every
progress.csv row found as one event with the same step, tags and (float32) values. A resumed run adds a second
file that starts with a SessionLog START at the last step progress.csv kept.

Usage: tensorboard_test.py VILD_BINARY
"""
import csv
import glob
import os
import struct
import subprocess
import sys
import tempfile

import crc32c  # python3-crc32c

MASK_DELTA = 0xA282EAD8


def masked(data):
    c = crc32c.crc32c(data)
    return (((c >> 15) | (c << 17)) + MASK_DELTA) & 0xFFFFFFFF


def records(path):
    data = open(path, "rb").read()
    pos = 0
    while pos < len(data):
        (n,) = struct.unpack_from("<Q", data, pos)
        (len_crc,) = struct.unpack_from("<I", data, pos + 8)
        assert len_crc == masked(data[pos:pos + 8]), f"{path}: bad length CRC at byte {pos}"
        body = data[pos + 12:pos + 12 + n]
        (body_crc,) = struct.unpack_from("<I", data, pos + 12 + n)
        assert body_crc == masked(body), f"{path}: bad data CRC at byte {pos}"
        yield body
        pos += 12 + n + 4


def fields(buf):
    """(field number, wire type, value) of a protocol buffer message."""
    pos = 0

    def varint():
        nonlocal pos
        v = shift = 0
        while True:
            b = buf[pos]
            pos += 1
            v |= (b & 0x7F) << shift
            shift += 7
            if b < 0x80:
                return v

    while pos < len(buf):
        key = varint()
        field, wire = key >> 3, key & 7
        if wire == 0:
            yield field, wire, varint()
        elif wire == 1:
            yield field, wire, buf[pos:pos + 8]
            pos += 8
        elif wire == 5:
            yield field, wire, buf[pos:pos + 4]
            pos += 4
        elif wire == 2:
            n = varint()
            yield field, wire, buf[pos:pos + n]
            pos += n
        else:
            raise AssertionError(f"wire type {wire}")


def event(body):
    e = {"scalars": {}}
    for f, w, v in fields(body):
        if f == 1 and w == 1:
            e["wall_time"] = struct.unpack("<d", v)[0]
        elif f == 2 and w == 0:
            e["step"] = v
        elif f == 3 and w == 2:
            e["file_version"] = v.decode()
        elif f == 5 and w == 2:  # Summary
            for vf, vw, value in fields(v):
                assert vf == 1 and vw == 2
                tag = val = None
                for tf, tw, tv in fields(value):
                    if tf == 1:
                        tag = tv.decode()
                    elif tf == 2 and tw == 5:
                        val = struct.unpack("<f", tv)[0]
                e["scalars"][tag] = val
        elif f == 6 and w == 2:  # SessionLog
            e["session_status"] = dict((sf, sv) for sf, _, sv in fields(v)).get(1)
    return e


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def check_rows_against_events(run, events):
    rows = list(csv.DictReader(open(os.path.join(run, "progress.csv"))))
    scalar_events = [e for e in events if e["scalars"]]
    by_step = {}
    for e in scalar_events:
        by_step[e["step"]] = e  # a resumed file's later event for a step replaces the purged one
    assert rows, "no progress rows"
    for row in rows:
        step = int(row["time/total_timesteps"])
        assert step in by_step, f"no event at step {step}"
        s = by_step[step]["scalars"]
        for k, v in row.items():
            if k == "time/total_timesteps" or v == "":
                continue
            assert k in s, f"step {step}: tag {k} missing"
            want = f32(float(v))
            assert abs(s[k] - want) <= 1e-6 * max(1.0, abs(want)), f"step {step} {k}: {s[k]} != {want}"
    return len(rows)


def main():
    vild = sys.argv[1]
    tmp = tempfile.mkdtemp(prefix="vild_tb_")
    run = os.path.join(tmp, "run")
    common = ["--set", "eval_every=500", "random_steps=500", "update_after=500", "checkpoint_every=1000",
              "eval_episodes=2"]
    subprocess.run([vild, "rl", "--algo", "sac", "--env", "Pendulum-v0", "--steps", "1000", "--seed", "1",
                    "--out", run] + common, check=True, stdout=subprocess.DEVNULL)
    files = sorted(glob.glob(os.path.join(run, "events.out.tfevents.*")))
    assert len(files) == 1, files
    first = [event(b) for b in records(files[0])]
    assert first[0].get("file_version") == "brain.Event:2", first[0]
    assert all(e["wall_time"] > 1.6e9 for e in first)
    n = check_rows_against_events(run, first)
    last_row = int(list(csv.DictReader(open(os.path.join(run, "progress.csv"))))[-1]["time/total_timesteps"])
    print(f"{files[0]}: {len(first)} records, {n} progress rows matched")

    subprocess.run([vild, "rl", "--resume", run, "--steps", "2000"], check=True, stdout=subprocess.DEVNULL)
    files = sorted(glob.glob(os.path.join(run, "events.out.tfevents.*")), key=os.path.getmtime)
    assert len(files) == 2, files
    second = [event(b) for b in records(files[1])]
    assert second[0].get("file_version") == "brain.Event:2"
    assert second[1].get("session_status") == 1, second[1]  # START
    rows = list(csv.DictReader(open(os.path.join(run, "progress.csv"))))
    kept_before = [int(r["time/total_timesteps"]) for r in rows if int(r["time/total_timesteps"]) <= second[1]["step"]]
    assert kept_before and max(kept_before) == last_row, (second[1]["step"], kept_before, last_row)
    n = check_rows_against_events(run, first + second)
    print(f"resumed: SessionLog START at step {second[1]['step']}; {n} progress rows matched across both files")
    print("PASS")


if __name__ == "__main__":
    main()
