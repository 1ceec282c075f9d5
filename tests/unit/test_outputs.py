"""Output folders (ascentopt/outputs.py, issue 14 "Lost work"): ``--out`` is checked before any
work, a run locks its folder, every file is replaced whole.

The CLI cases give a mission path that does not exist: when ``--out`` is refused with its own
message (not "cannot read mission file"), it was checked before the mission was even read.
"""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from ascentopt.cli import main as run_ascentopt
from ascentopt.jsonio import write_json, write_text_atomic
from ascentopt.outputs import LOCK_NAME, OutputError, OutputLock, check_output_folder, claim_output_folder, replacing

ROOT = Path(__file__).resolve().parents[2]
NO_MISSION = "no/such/mission.toml"

#: every command that takes --out, with the arguments it needs besides the mission and --out
COMMANDS = [["solve"], ["newton"], ["closed-loop"], ["compare"], ["verify"], ["montecarlo"],
            ["study", "split"], ["study", "fractions"], ["study", "sensitivities"],
            ["study", "payload-map", "--altitudes", "300", "--inclinations", "30"]]


def cli(capsys, command: list[str], out) -> tuple[int, str]:
    code = run_ascentopt([*command[:2 if command[0] == "study" else 1], NO_MISSION, "--out", str(out),
                          *command[2 if command[0] == "study" else 1:]])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err.strip()


# -- checked before any work ---------------------------------------------------------------------------

@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: " ".join(c[:2]))
def test_out_naming_a_file_is_refused_before_the_mission_is_read(tmp_path, capsys, command):
    existing = tmp_path / "result.json"
    existing.write_text("{}")
    code, err = cli(capsys, command, existing)
    assert code == 2
    assert err == f"error: --out {existing}: is a file, not a folder"
    assert existing.read_text() == "{}"


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: " ".join(c[:2]))
def test_out_under_a_file_is_refused_before_the_mission_is_read(tmp_path, capsys, command):
    existing = tmp_path / "a file"
    existing.write_text("")
    code, err = cli(capsys, command, existing / "out")
    assert code == 2
    assert err == f"error: --out {existing / 'out'}: {existing} is a file, so no folder can be made under it"


@pytest.mark.parametrize("folder", ["/proc/ascentopt-out", "/proc/self"])
def test_out_where_no_file_can_be_written_is_refused(capsys, folder):
    """As root, chmod stops nothing; /proc refuses new folders and files whoever asks."""
    code, err = cli(capsys, ["solve"], folder)
    assert code == 2
    assert err.startswith(f"error: --out {folder}: ") and ("cannot be made" in err or "no file can be written" in err)


def test_an_empty_out_is_refused(capsys):
    code, err = cli(capsys, ["solve"], "")
    assert code == 2 and err == "error: --out: is empty; give the folder to write into"


def test_a_new_folder_is_made_and_removed_again_when_the_run_writes_nothing(tmp_path, capsys):
    """The mission cannot be read (exit 2): the folders made for its output do not stay behind."""
    out = tmp_path / "new" / "out"
    code, err = cli(capsys, ["solve"], out)
    assert code == 2 and "cannot read mission file" in err
    assert not (tmp_path / "new").exists()


def test_check_output_folder_returns_the_folders_it_made(tmp_path):
    made = check_output_folder(tmp_path / "a" / "b")
    assert made == [tmp_path / "a", tmp_path / "a" / "b"] and (tmp_path / "a" / "b").is_dir()
    assert check_output_folder(tmp_path / "a" / "b") == []
    assert list((tmp_path / "a" / "b").iterdir()) == []          # the probe file is gone


# -- the lock ---------------------------------------------------------------------------------------------

def test_a_second_run_into_a_locked_folder_is_refused_with_the_folder_named(tmp_path, capsys):
    out = tmp_path / "out"
    with claim_output_folder(out):
        code, err = cli(capsys, ["solve"], out)
        assert code == 2
        assert err == (f"error: --out {out}: another ascentopt run (process {os.getpid()}) is writing into this "
                       f"folder (it holds {out / LOCK_NAME}); wait for it to finish or choose another folder")
        with pytest.raises(OutputError, match="another ascentopt run"):
            OutputLock(out).acquire()
    # released: the next run gets it, and no lock file stays
    assert not (out / LOCK_NAME).exists()
    with claim_output_folder(out) as lock:
        assert (out / LOCK_NAME).read_text().strip() == str(os.getpid())
    assert lock.path == out / LOCK_NAME and not lock.path.exists()


def test_two_cli_solves_into_one_folder_the_second_is_refused(tmp_path):
    """Two processes: the first holds the lock (as a long solve does), the second is refused at once."""
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    holder = subprocess.Popen([sys.executable, "-c",
                               "import sys, time\nfrom ascentopt.outputs import claim_output_folder\n"
                               f"lock = claim_output_folder({str(out)!r})\nprint('locked', flush=True)\n"
                               "time.sleep(60)\n"], stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert holder.stdout.readline().strip() == "locked"
        second = subprocess.run([sys.executable, "-m", "ascentopt", "solve", str(ROOT / "problems/thesis_300km.toml"),
                                 "--out", str(out)], capture_output=True, text=True, env=env, timeout=120)
        assert second.returncode == 2
        assert second.stderr.strip() == (f"error: --out {out}: another ascentopt run (process {holder.pid}) is "
                                         f"writing into this folder (it holds {out / LOCK_NAME}); wait for it to "
                                         f"finish or choose another folder")
        assert second.stdout == "" and sorted(p.name for p in out.iterdir()) == [LOCK_NAME]
    finally:
        holder.kill()
        holder.wait()


def test_the_lock_of_a_killed_run_blocks_nothing(tmp_path):
    """SIGKILL leaves the lock file behind; the kernel has released the flock on it."""
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    killed = subprocess.run([sys.executable, "-c",
                             "import os, signal\nfrom ascentopt.outputs import claim_output_folder\n"
                             f"lock = claim_output_folder({str(out)!r})\nos.kill(os.getpid(), signal.SIGKILL)\n"],
                            env=env, timeout=60)
    assert killed.returncode == -signal.SIGKILL
    assert (out / LOCK_NAME).exists()
    with claim_output_folder(out) as lock:
        assert lock.path.read_text().strip() == str(os.getpid())


# -- files replaced whole ----------------------------------------------------------------------------------

def test_a_writer_that_fails_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "trajectory.png"
    target.write_bytes(b"old")

    def dying_writer():
        with replacing(target) as temporary:
            temporary.write_bytes(b"half a fi")
            raise RuntimeError("the writer died")

    with pytest.raises(RuntimeError, match="the writer died"):
        dying_writer()
    assert target.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["trajectory.png"]
    with replacing(target) as temporary:
        assert temporary.parent == tmp_path and temporary.suffix == ".png" and target.read_bytes() == b"old"
        temporary.write_bytes(b"new")
    assert target.read_bytes() == b"new" and [p.name for p in tmp_path.iterdir()] == ["trajectory.png"]


def test_files_get_the_permissions_of_a_plain_open(tmp_path):
    umask = os.umask(0o022)
    try:
        for path in (write_json(tmp_path / "a.json", {"x": 1}), write_text_atomic(tmp_path / "b.md", "text")):
            assert stat.S_IMODE(path.stat().st_mode) == 0o644, path
    finally:
        os.umask(umask)


def test_the_cli_writes_every_file_through_a_rename(tmp_path, monkeypatch):
    """``solve --out`` writes result.json, trajectory.csv and two PNGs, each by os.replace."""
    from ascentopt.plotting import save_result_plots
    from tests.conftest import solved
    renamed = []
    real = os.replace
    monkeypatch.setattr(os, "replace", lambda a, b: (renamed.append(Path(b).name), real(a, b))[1])
    result = solved("thesis_300km")
    paths = result.write(tmp_path) + save_result_plots(result, tmp_path)
    assert sorted(renamed) == sorted(p.name for p in paths) == ["ground_track.png", "result.json",
                                                               "trajectory.csv", "trajectory.png"]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(renamed)
