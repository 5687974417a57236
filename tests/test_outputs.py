"""What disasm writes and removes (issue 23): only files it can prove it wrote are ever removed,
a folder of someone else's is refused whole, two commands never write one folder at once."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap

import pytest

from disasm.atomic import write_text
from disasm.errors import InputError
from disasm.outputs import JOURNAL, claim, created, file_target, in_use, is_ours, make_folder

OWNED = ("summary.json", "matrix_*.png", "trials")


def filled(folder):
    """A folder as a command leaves it: a file, a glob's file, a tree of runs."""
    with claim(folder, OWNED):
        write_text(folder / "summary.json", "{}\n")
        write_text(folder / "matrix_c1.png", "png")
        make_folder(folder / "trials" / "c1_b1")
        write_text(folder / "trials" / "c1_b1" / "outcome.json", "{}\n")
        with created(folder / "trials" / "c1_b1" / "run.mcap") as f:
            f.write(b"mcap")


def test_a_claimed_folder_is_cleared_of_what_disasm_wrote_and_of_nothing_else(tmp_path):
    filled(tmp_path / "out")
    (tmp_path / "out" / "notes.txt").write_text("mine")  # beside: no name disasm writes
    taken = claim(tmp_path / "out", OWNED)
    taken.release()
    assert taken.removed == ("summary.json", "matrix_c1.png", "trials")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [JOURNAL, "notes.txt"]


@pytest.mark.parametrize(
    "theirs",
    ["matrix_x.png", "trials/c1_b1/mine.txt", "trials/mine/x.yaml", "summary.json"],
)
def test_a_file_of_theirs_where_disasm_writes_refuses_the_claim_and_removes_nothing(
    tmp_path, theirs
):
    out = tmp_path / "out"
    filled(out)
    path = out / theirs
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("theirs")  # summary.json: changed since disasm wrote it
    before = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    with pytest.raises(InputError) as refused:
        claim(out, OWNED)
    (problem,) = refused.value.problems
    assert theirs in problem.message and "nothing was removed" in problem.message
    assert sorted(str(p.relative_to(out)) for p in out.rglob("*")) == before
    assert path.read_text() == "theirs"


def test_a_folder_disasm_did_not_write_is_refused_untouched(tmp_path):
    (tmp_path / "piles").mkdir()
    (tmp_path / "piles" / "my_scene.yaml").write_text("name: mine\n")
    with pytest.raises(InputError, match="holds files disasm did not write"):
        claim(tmp_path, ("piles",))
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["my_scene.yaml", "piles"]


def test_an_empty_path_and_a_file_are_no_folders(tmp_path):
    (tmp_path / "file").write_text("x")
    for folder, why in (
        ("", "the folder is empty"),
        (tmp_path / "file", "is a file, not a folder"),
    ):
        with pytest.raises(InputError, match=why):
            claim(folder, OWNED)
    assert (tmp_path / "file").read_text() == "x"


def test_a_copied_folder_is_still_disasm_s_but_a_file_edited_in_it_is_not(tmp_path):
    filled(tmp_path / "a")
    shutil.copytree(tmp_path / "a", tmp_path / "b")
    assert is_ours(tmp_path / "b" / "summary.json")
    (tmp_path / "b" / "summary.json").write_text('{"edited": 1}\n')
    assert not is_ours(tmp_path / "b" / "summary.json")


def test_a_file_whose_writer_was_killed_is_ours_by_its_inode(tmp_path):
    out = tmp_path / "out"
    code = textwrap.dedent(f"""
        import os, signal
        from pathlib import Path
        from disasm.outputs import claim, created
        claim(Path({str(out)!r}), ("run.mcap",))
        with created(Path({str(out)!r}) / "run.mcap") as f:
            f.write(b"half a log")
            f.flush()
            os.kill(os.getpid(), signal.SIGKILL)
    """)
    subprocess.run([sys.executable, "-c", code], check=False)
    assert (out / "run.mcap").read_bytes() == b"half a log"
    assert is_ours(out / "run.mcap")
    with claim(out, ("run.mcap",)) as taken:
        assert taken.removed == ("run.mcap",)


def _killed_after(acts: int, do) -> bool:
    """Run `do` in a forked child that SIGKILLs itself right after its `acts`-th system call
    that makes, changes or removes a file; whether it was killed before `do` ended."""
    import builtins
    import io
    import signal

    pid = os.fork()
    if pid == 0:  # the child: never returns into pytest
        count = [0]

        def counted(call):
            def wrapped(*args, **kwargs):
                result = call(*args, **kwargs)
                count[0] += 1
                if count[0] == acts:
                    os.kill(os.getpid(), signal.SIGKILL)
                return result

            return wrapped

        for name in ("open", "write", "replace", "mkdir", "unlink", "rmdir", "ftruncate"):
            setattr(os, name, counted(getattr(os, name)))
        builtins.open = io.open = counted(io.open)
        try:
            do()
        finally:
            os._exit(0)
    _, status = os.waitpid(pid, 0)
    return os.WIFSIGNALED(status)


def test_a_command_killed_at_any_system_call_leaves_a_folder_a_rerun_can_claim(tmp_path):
    # SIGKILL between making a file and noting it once left a file no rerun could prove
    out = tmp_path / "out"
    filled(out)  # the killed run sweeps and compacts what an earlier one wrote
    killed = 0
    while _killed_after(killed + 1, lambda: filled(out)):
        killed += 1
        with claim(out, OWNED) as taken:  # refused if anything left is not provably ours
            assert in_use(out) is not None
        assert sorted(p.name for p in out.iterdir()) == [JOURNAL], (killed, taken.removed)
        filled(out)
    assert killed > 50  # every call of a whole run was a place to die


def test_a_second_claim_of_a_folder_in_use_is_refused_naming_the_first(tmp_path):
    with claim(tmp_path / "out", OWNED, command="disasm benchmark --seed 0"):
        assert "disasm benchmark --seed 0" in (in_use(tmp_path / "out") or "")
        with pytest.raises(InputError) as refused:
            claim(tmp_path / "out", OWNED, command="disasm benchmark --seed 1")
        message = refused.value.problems[0].message
        assert "in use by disasm benchmark --seed 0 (pid " in message
    assert in_use(tmp_path / "out") is None
    claim(tmp_path / "out", OWNED).release()  # free again once the first let go


def test_write_text_replaces_only_a_regular_file_that_is_not_an_input(tmp_path):
    scene = tmp_path / "scene.yaml"
    scene.write_text("name: x\n")
    with pytest.raises(InputError, match="this command's input"):
        file_target(scene, "--out", [scene])
    with pytest.raises(InputError, match="a folder or empty"):
        file_target(tmp_path, "--out")
    os.mkfifo(tmp_path / "pipe")
    with pytest.raises(InputError, match="a named pipe, not a regular file"):
        write_text(tmp_path / "pipe", "x")
    os.symlink(scene, tmp_path / "link.yaml")
    with pytest.raises(InputError, match="a symbolic link"):
        write_text(tmp_path / "link.yaml", "x")
    assert scene.read_text() == "name: x\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.yaml", "pipe", "scene.yaml"]


def test_a_file_of_theirs_in_a_journaled_folder_is_never_written_over(tmp_path):
    with claim(tmp_path, ("report.md",)):
        (tmp_path / "index.json").write_text("theirs")
        with pytest.raises(InputError, match="disasm did not write it"):
            write_text(tmp_path / "index.json", "ours")
    assert (tmp_path / "index.json").read_text() == "theirs"


def test_the_journal_forgets_what_is_gone(tmp_path):
    def records() -> int:
        return sum('"p"' in line for line in (tmp_path / "out" / JOURNAL).read_text().splitlines())

    filled(tmp_path / "out")
    once = records()
    for _ in range(3):
        filled(tmp_path / "out")
    assert records() == once  # each run's claim drops the records of what it removed


def test_a_folder_inside_another_s_keeps_its_own_journal_and_lock(tmp_path):
    filled(tmp_path / "runs")
    with claim(tmp_path / "runs" / "trials" / "a", ("run.mcap",)):  # new: a journal of its own
        write_text(tmp_path / "runs" / "trials" / "a" / "run.mcap", "log")
        with claim(tmp_path / "runs" / "trials" / "b", ("run.mcap",)):  # a sibling is not locked
            pass
    assert (tmp_path / "runs" / "trials" / "a" / JOURNAL).is_file()
    with claim(tmp_path / "runs", OWNED) as taken:  # the outer sweep proves it by that journal
        assert "trials" in taken.removed
    assert not (tmp_path / "runs" / "trials").exists()
