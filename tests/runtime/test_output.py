"""``beetleleg_gen.output``: the safe file writer, and output folders that only their own tool replaces."""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time
import weakref

import pytest

from beetleleg_gen.cli import run_cli
from beetleleg_gen.errors import InputError
from beetleleg_gen.output import OutputFolder, file_target, write_file

SWEEP, AUDIT = "beetleleg_gen.sweep", "beetleleg_gen.audit"


def _names(folder):
    return sorted(p.name for p in folder.iterdir())


@pytest.fixture
def umask_027():
    old = os.umask(0o027)
    yield
    os.umask(old)


# -- write_file --------------------------------------------------------------------------------

def test_a_new_file_gets_the_umasks_mode_and_an_existing_one_keeps_its_own(tmp_path, umask_027):
    new = write_file(tmp_path / "new.csv", "a\n")
    assert new.read_text() == "a\n" and stat.S_IMODE(new.stat().st_mode) == 0o640
    old = tmp_path / "old.csv"
    old.write_text("before")
    old.chmod(0o604)
    write_file(old, b"after")
    assert old.read_bytes() == b"after" and stat.S_IMODE(old.stat().st_mode) == 0o604
    assert _names(tmp_path) == ["new.csv", "old.csv"]            # no temporary file left


def test_a_symbolic_link_is_written_through_and_stays_a_link(tmp_path):
    (tmp_path / "real.csv").write_text("before")
    link = tmp_path / "link.csv"
    link.symlink_to("real.csv")
    assert write_file(link, "after") == tmp_path / "real.csv"
    assert link.is_symlink() and (tmp_path / "real.csv").read_text() == "after"


def test_non_regular_files_and_bad_paths_are_refused_and_left_alone(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    (tmp_path / "dir").mkdir()
    (tmp_path / "dangling").symlink_to("missing.csv")
    (tmp_path / "to_fifo").symlink_to("fifo")
    cases = [(fifo, "is not a regular file"), (tmp_path / "to_fifo", "is not a regular file"),
             (tmp_path / "dir", "is a folder"), (tmp_path / "dangling", "which does not exist"),
             (tmp_path / "nope" / "t.csv", "does not exist"), ("", "is empty"), ("/dev/null", "not a regular file")]
    for path, needle in cases:
        with pytest.raises(InputError, match=needle) as exc:
            write_file(path, "x", what="trajectory")
        assert "\n" not in str(exc.value) and str(exc.value).startswith(f"trajectory {str(path)!r}")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and (tmp_path / "dangling").is_symlink()
    assert _names(tmp_path) == ["dangling", "dir", "fifo", "to_fifo"]
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_folder_that_cannot_be_written_is_one_line_and_leaves_nothing(tmp_path):
    plain = tmp_path / "plain"                   # as any user on any system: the parent is a regular file
    plain.write_text("x")
    with pytest.raises(InputError, match=r"^trajectory '.*plain/t\.csv' cannot be written: ") as exc:
        write_file(plain / "t.csv", "x", what="trajectory")
    assert "\n" not in str(exc.value)
    assert file_target(tmp_path / "t.csv") == tmp_path / "t.csv"


def test_an_interrupt_while_writing_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "t.csv"
    target.write_text("before")

    def interrupt(fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "fsync", interrupt)
    with pytest.raises(KeyboardInterrupt):
        write_file(target, "after")
    assert _names(tmp_path) == ["t.csv"] and target.read_text() == "before"


# -- OutputFolder ------------------------------------------------------------------------------

def _make(target, tool, files=None, meta=None):
    with OutputFolder(target, tool=tool) as out:
        for name, text in (files or {"a.csv": "a\n"}).items():
            out.write_text(name, text)
        return out.commit(meta or {})


def test_the_constructor_writes_nothing_and_the_with_block_cleans_up_after_an_error(tmp_path):
    out = OutputFolder(tmp_path / "new" / "deeper" / "x", tool=SWEEP)
    assert _names(tmp_path) == []
    with pytest.raises(RuntimeError):
        with out:
            out.write_text("a.csv", "a\n")
            assert sorted(p.name for p in (tmp_path / "new" / "deeper").iterdir())[0].startswith(".x.")
            raise RuntimeError("boom")
    assert _names(tmp_path) == []                                  # temporary folder, lock, parents: gone


def test_a_folder_is_replaced_only_by_the_tool_that_wrote_it(tmp_path):
    target = tmp_path / "x"
    _make(target, SWEEP)
    assert json.loads((target / "manifest.json").read_text())["generator"] == SWEEP
    with pytest.raises(InputError, match=f"holds the output of {SWEEP} .*not of {AUDIT}"):
        OutputFolder(target, tool=AUDIT)
    _make(target, SWEEP, {"b.csv": "b\n"})                          # the same tool: replaced
    assert _names(target) == ["b.csv", "manifest.json"]
    assert _names(tmp_path) == ["x"]
    empty = tmp_path / "empty"
    empty.mkdir()
    _make(empty, AUDIT)
    assert json.loads((empty / "manifest.json").read_text())["generator"] == AUDIT


@pytest.mark.parametrize("change,needle", [
    (lambda t: (t / "notes.md").write_text("mine"), "holds 'notes.md', which beetleleg_gen.sweep did not write"),
    (lambda t: (t / "a.csv").write_text("edited\n"), "holds 'a.csv', changed since"),
    (lambda t: (t / "sub").mkdir(), "holds 'sub', which"),
    (lambda t: (t / "manifest.json").unlink(), "not an output of this tool"),
], ids=["extra file", "changed file", "extra folder", "no manifest"])
def test_anything_the_tool_did_not_write_there_is_refused_naming_it(tmp_path, change, needle):
    target = tmp_path / "x"
    _make(target, SWEEP)
    change(target)
    before = {p.name: p.is_dir() or p.read_bytes() for p in target.iterdir()}
    with pytest.raises(InputError, match=needle) as exc:
        OutputFolder(target, tool=SWEEP)
    assert "\n" not in str(exc.value)
    assert {p.name: p.is_dir() or p.read_bytes() for p in target.iterdir()} == before


def test_a_file_added_while_the_run_writes_is_found_at_commit(tmp_path):
    target = tmp_path / "x"
    _make(target, SWEEP)
    with pytest.raises(InputError, match="'notes.md'"):
        with OutputFolder(target, tool=SWEEP) as out:
            out.write_text("b.csv", "b\n")
            (target / "notes.md").write_text("mine")
            out.commit({})
    assert _names(target) == ["a.csv", "manifest.json", "notes.md"] and _names(tmp_path) == ["x"]


def test_manifests_from_before_the_tags_count_for_the_tool_they_name(tmp_path):
    target = tmp_path / "x"
    _make(target, SWEEP, meta={"tool": AUDIT})            # what audit wrote before: generator sweep, tool audit
    manifest = json.loads((target / "manifest.json").read_text())
    manifest["generator"] = SWEEP
    (target / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(InputError, match=f"holds the output of {AUDIT}"):
        OutputFolder(target, tool=SWEEP)
    _make(target, AUDIT)


def test_a_second_writer_of_the_same_folder_is_refused_naming_the_first(tmp_path):
    target = tmp_path / "x"
    with OutputFolder(target, tool=SWEEP) as out:
        assert (tmp_path / ".x.lock").read_text() == f"{os.getpid()}\n"
        with pytest.raises(InputError, match=rf"--out '{target}' is being written by another run "
                                             rf"\(pid {os.getpid()}\); wait or choose another folder"):
            with OutputFolder(target, tool=SWEEP):
                pass
        out.write_text("a.csv", "a\n")
        out.commit({})
    assert _names(tmp_path) == ["x"] and _names(target) == ["a.csv", "manifest.json"]


def test_temporary_folders_of_dead_runs_are_removed_by_the_next_run(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    target = tmp_path / "x"
    _make(target, SWEEP)
    stale = [tmp_path / f".x.tmp-{dead.pid}-0123456789ab", tmp_path / f".x.old-{dead.pid}-0123456789ab"]
    live = tmp_path / ".x.tmp-1-0123456789ab"                      # pid 1 is alive: not ours to remove
    other = tmp_path / f".y.tmp-{dead.pid}-0123456789ab"           # another target's
    for p in stale + [live, other]:
        p.mkdir()
        (p / "f.csv").write_text("partial")
    _make(target, SWEEP)
    assert _names(tmp_path) == sorted([live.name, other.name, "x"])


def test_an_interrupt_swallowed_on_the_way_still_ends_the_run_130_without_output(tmp_path, capsys):
    target = tmp_path / "x"
    before = signal.getsignal(signal.SIGINT)

    def main(argv):
        with OutputFolder(target, tool=SWEEP) as out:
            out.write_text("a.csv", "a\n")
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(1)
            except BaseException:        # a library that swallows it (numba's cache load has been seen to)
                pass
            out.commit({})
        return 0

    assert run_cli("prog", main, []) == 130
    assert capsys.readouterr().err == "prog: interrupted (SIGINT)\n"
    assert _names(tmp_path) == [] and signal.getsignal(signal.SIGINT) is before


def test_an_interrupt_python_ignores_in_a_weakref_callback_stops_the_next_write_quietly(tmp_path, capsys):
    target = tmp_path / "x"

    class Leaf:
        pass

    def callback(ref):
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(10000):        # the handler runs in here, where Python ignores what it raises
            pass

    def main(argv):
        with OutputFolder(target, tool=SWEEP) as out:
            out.write_text("a.csv", "a\n")
            leaf = Leaf()
            ref = weakref.ref(leaf, callback)
            del leaf
            assert ref() is None           # the callback ran; the interrupt raised in it was ignored
            out.write_text("b.csv", "b\n")
            out.commit({})
        return 0

    assert run_cli("prog", main, []) == 130
    assert capsys.readouterr().err == "prog: interrupted (SIGINT)\n"       # no "Exception ignored in ..."
    assert _names(tmp_path) == []
