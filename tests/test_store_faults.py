"""The sweep store survives its faults with nothing lost, each tested on real files and real
processes: a torn last line (a write cut short), an unreadable line in the middle, an append
after a fragment, two ``study run`` on one store, and an ``--out`` that cannot be written."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rotor_gym.analysis.sweep import load_study
from rotor_gym.analysis.sweep.store import (
    StoreLocked,
    append_record,
    load_store,
    store_lock,
    store_path,
)
from rotor_gym.cli import main
from tests.test_sweep import small_spec

SPEC = small_spec("store faults")

CLI = "import sys; from rotor_gym.cli import main; sys.exit(main(sys.argv[1:]))"


def _spec(tmp_path: Path, text: str = SPEC, name: str = "faults") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def _run(capsys, *args: str) -> tuple[int, dict | None, str]:
    code = main(list(args) + ["--json"])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if out.strip() else None), err


def _lines(path: Path) -> list[dict]:
    return [json.loads(s) for s in path.read_text().splitlines()]


@pytest.fixture(scope="module")
def stored(tmp_path_factory) -> tuple[Path, Path, bytes]:
    """A finished three-point study: its spec, its --out and the store's bytes."""
    tmp = tmp_path_factory.mktemp("stored")
    spec = _spec(tmp)
    out = tmp / "out"
    assert main(["study", "run", str(spec), "--out", str(out), "--workers", "0",
                 "--no-plot", "--json"]) == 0
    return spec, out, store_path(out, "faults").read_bytes()


def _copy(stored, tmp_path: Path) -> tuple[Path, Path, Path]:
    spec, _, data = stored
    out = tmp_path / "out"
    out.mkdir()
    store = store_path(out, "faults")
    store.write_bytes(data)
    return spec, out, store


def test_torn_last_line_is_cut_back_reported_and_recomputed(stored, tmp_path, capsys):
    spec, out, store = _copy(stored, tmp_path)
    whole = _lines(store)
    os.truncate(store, store.stat().st_size - 5)           # truncate -s -5: a write cut short
    # a reader reports it, changes nothing and counts the point as missing, not as stored
    code, doc, err = _run(capsys, "study", "plot", str(spec), "--out", str(out))
    entry = doc["studies"][0]
    assert code == 0 and entry["points"] == 2 and entry["missing"] == 1 and entry["of"] == 3
    assert "1 incomplete record at the end" in err and str(store) in err
    assert store.read_bytes() == stored[2][:-5]
    # the next run cuts it back, says so in one line, keeps the fragment, recomputes one point
    code, doc, err = _run(capsys, "study", "run", str(spec), "--out", str(out), "--workers",
                          "0", "--no-plot")
    assert code == 0
    notes = [line for line in err.splitlines() if "incomplete record" in line]
    assert notes == [f"rotor-gym study: note: dropped 1 incomplete record at the end of "
                     f"{store} ({len(stored[2].splitlines()[-1]) - 4} bytes, kept in "
                     f"{store}.rejected); it will be recomputed"]
    after = _lines(store)                                    # every line whole and readable
    assert len(after) == 3 and after[:2] == whole[:2] and after[2]["key"] == whole[2]["key"]
    assert after[2]["controls_rad"] == whole[2]["controls_rad"]
    side = Path(f"{store}.rejected").read_bytes()
    assert stored[2].splitlines()[-1][:-4] in side
    assert doc["studies"][0]["store_notes"] == [n.split("note: ", 1)[1] for n in notes]
    # and the store is whole again: nothing reported, nothing recomputed
    code, doc, err = _run(capsys, "study", "run", str(spec), "--out", str(out), "--workers",
                          "0", "--no-plot")
    assert "note:" not in err and _lines(store) == after


def test_unreadable_middle_line_is_reported_by_number_and_its_point_recomputed(
        stored, tmp_path, capsys):
    spec, out, store = _copy(stored, tmp_path)
    lines = store.read_bytes().split(b"\n")
    good = lines[1]
    lines[1] = good[:40] + b"\xff garbage"                   # line 2: neither UTF-8 nor JSON
    store.write_bytes(b"\n".join(lines))
    contents = load_store(store)
    assert [n for n, _ in contents.bad_lines] == [2] and len(contents.records) == 2
    code, doc, err = _run(capsys, "study", "plot", str(spec), "--out", str(out))
    assert code == 0 and doc["studies"][0]["missing"] == 1
    assert f"{store} line 2: unreadable record (not UTF-8" in err
    code, doc, err = _run(capsys, "study", "run", str(spec), "--out", str(out), "--workers",
                          "0", "--no-plot")
    assert code == 0
    assert f"{store} line 2: unreadable record (not UTF-8 at byte 40); moved to " \
           f"{store}.rejected, its point will be recomputed" in err
    after = _lines(store)
    assert len(after) == 3
    assert {r["key"] for r in after} == {p.key for p in load_study(spec).points}
    assert json.loads(good)["key"] == after[2]["key"]        # the lost point, computed again
    assert good[:40] + b"\xff garbage" in Path(f"{store}.rejected").read_bytes()


def test_append_after_a_fragment_starts_on_a_new_line(tmp_path):
    store = tmp_path / "s.jsonl"
    store.write_bytes(b'{"key":"a","status":"ok"}\n{"key":"b","sta')   # torn, no newline
    append_record(store, {"key": "c", "status": "ok"})
    text = store.read_text()
    assert text.endswith('\n{"key":"c","status":"ok"}\n')
    contents = load_store(store)
    assert set(contents.records) == {"a", "c"} and [n for n, _ in contents.bad_lines] == [2]
    append_record(store, {"key": "d", "status": "ok"})        # a whole file: no blank line
    assert store.read_text().endswith('"ok"}\n{"key":"d","status":"ok"}\n')


def test_an_out_that_cannot_be_written_is_refused_before_any_point(stored, tmp_path, capsys):
    spec = stored[0]
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder\n")
    for out, why in (("/proc/x", "No such file or directory"),
                     (str(blocker / "out"), "Not a directory")):
        t0 = time.perf_counter()
        code, doc, err = _run(capsys, "study", "run", str(spec), "--out", out, "--workers", "2")
        assert code == 2 and doc["error"]["key"] == "--out", (doc, err)
        assert err.strip().splitlines() == [f"rotor-gym study: error: --out {out}: cannot be "
                                            f"written ({why}); the results could not be stored"]
        assert time.perf_counter() - t0 < 30               # refused, not computed and lost


LONG = SPEC.replace("values = [0.1, 0.2, 0.3]",
                    "values = [" + ", ".join(f"{0.002 * i:.3f}" for i in range(200)) + "]")


def _wait_for(check, what: str, timeout: float = 120.0) -> None:
    deadline = time.time() + timeout
    while not check():
        assert time.time() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


def test_two_runs_on_one_store_do_not_both_compute(tmp_path):
    """A second ``study run`` on a store in use refuses, naming the first (pid and host); with
    ``--wait`` it queues behind it and, when the first is stopped, goes on with the points the
    first did not store: no point is computed twice."""
    spec = _spec(tmp_path, LONG, "long")
    out = tmp_path / "out"
    store, lock, log = store_path(out, "long"), out / "long.jsonl.lock", tmp_path / "wait.err"
    args = [sys.executable, "-c", CLI, "study", "run", str(spec), "--out", str(out),
            "--workers", "0", "--no-plot"]
    first_err = tmp_path / "first.err"
    with open(first_err, "w") as fh:         # its last lines go into a failure's message
        first = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=fh)
    waiter = None
    try:
        _wait_for(lambda: first.poll() is not None or (
            lock.exists() and lock.read_text() and store.exists() and store.read_bytes()),
            "the first run's first point")
        assert first.poll() is None
        second = subprocess.run(args + ["--json"], capture_output=True, text=True, timeout=120)
        assert second.returncode == 2
        err = second.stderr.strip().splitlines()
        assert len(err) == 1 and f"pid {first.pid} on " in err[0] and "--wait" in err[0], err
        assert json.loads(second.stdout)["error"]["kind"] == "store-locked"
        with pytest.raises(StoreLocked, match=f"pid {first.pid} on "):
            with store_lock(store):
                pass
        with store_lock(store_path(out, "other")):               # another study: not blocked
            pass
        with open(log, "w") as fh:
            waiter = subprocess.Popen(args + ["--wait"], stdout=subprocess.DEVNULL, stderr=fh)
        _wait_for(lambda: "waiting for" in log.read_text(), "the waiter's note")
        assert f"waiting for {store}, in use by another `rotor-gym study run` (pid " \
               f"{first.pid}" in log.read_text()
        assert first.poll() is None
        first.terminate()                                    # the waiter takes over
        code = first.wait(60)
        assert code == 143, (code, first_err.read_text()[-2000:])
        by_first = store.read_bytes()
        n_first = len(by_first.splitlines())
        _wait_for(lambda: len(store.read_bytes().splitlines()) >= n_first + 2,
                  "the waiter's points")
        waiter.terminate()
        assert waiter.wait(60) == 143
    finally:
        for proc in (first, waiter):
            if proc is not None and proc.poll() is None:
                proc.kill()
                proc.wait()
    after = store.read_bytes()
    keys = [r["key"] for r in _lines(store)]
    assert after.startswith(by_first) and len(keys) >= n_first + 2
    assert len(set(keys)) == len(keys)                       # no point computed twice
