"""``beetleleg_gen.output``: the safe file writer."""

from __future__ import annotations

import os
import stat

import pytest

from beetleleg_gen.errors import InputError
from beetleleg_gen.output import file_target, write_file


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
    with pytest.raises(InputError, match=r"^cannot write trajectory '/proc/beetleleg\.csv': ") as exc:
        write_file("/proc/beetleleg.csv", "x", what="trajectory")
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
