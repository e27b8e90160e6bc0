"""docs/new-cutter.md as a test: its commands and its Python block, run as they are written there,
must print what the page shows. A change of the model, of a message or of the example blade that
moves these figures fails here until the page is updated with the new output."""
import os
import re
import subprocess
import sys

import pytest

from conftest import REPO, agridem_program

PAGE = os.path.join(REPO, "docs", "new-cutter.md")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def fenced_blocks():
    """The page's fenced blocks in order: (info string, text)."""
    with open(PAGE, encoding="utf-8") as f:
        page = f.read()
    return [(m.group(1), m.group(2)) for m in re.finditer(r"^```(\w*)\n(.*?)^```\n", page, re.S | re.M)]


def block_after(command_prefix):
    """The command block that starts with `command_prefix`, and the block after it (its output)."""
    blocks = fenced_blocks()
    for i, (_, text) in enumerate(blocks):
        if text.startswith(command_prefix):
            return text, (blocks[i + 1][1] if i + 1 < len(blocks) else "")
    pytest.fail(f"docs/new-cutter.md: no block starting with {command_prefix!r}")


def run_page_command(line, cwd):
    """One command line of the page, with `build/apps/agridem` the program under test."""
    args = line.split()
    assert args[0] == "build/apps/agridem", line
    # The page quotes "7.85 g/cm^3" for the shell; split() keeps the quotes.
    joined = " ".join(args[1:])
    parts = [p.strip('"') for p in re.findall(r'"[^"]*"|\S+', joined)]
    done = subprocess.run([agridem_program(), *parts], cwd=cwd, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, f"{line}: exit code {done.returncode}\n{done.stdout}\n{done.stderr}"
    return done.stdout + done.stderr


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """A folder with the project's scenarios and meshes as the page's relative paths see them."""
    folder = tmp_path_factory.mktemp("new_cutter")
    for name in ("scenarios", "meshes"):
        os.symlink(os.path.join(REPO, name), folder / name)
    return folder


def test_step1_mesh_prints_what_the_page_shows(work):
    command, shown = block_after("build/apps/agridem mesh")
    assert run_page_command(command.strip(), work) == shown


def test_step3_check_prints_the_lines_the_page_shows(work):
    command, shown = block_after("build/apps/agridem check")
    printed = run_page_command(command.strip(), work).splitlines()
    for line in shown.splitlines():
        assert line in printed, f"{line!r} not printed by {command.strip()}"


def test_step4_preview_writes_a_png(work):
    command, _ = block_after("build/apps/agridem preview")
    run_page_command(command.strip(), work)
    with open(work / "setup.png", "rb") as f:
        assert f.read(8) == PNG_SIGNATURE


def test_steps5_and_6_runs_and_the_python_comparison_print_what_the_page_shows(work):
    commands, _ = block_after("build/apps/agridem run")
    for line in commands.strip().splitlines():
        run_page_command(line, work)
    python = [text for info, text in fenced_blocks() if info == "python"]
    assert len(python) == 1, "docs/new-cutter.md: one python block expected (step 6)"
    blocks = [text for _, text in fenced_blocks()]
    shown = blocks[blocks.index(python[0]) + 1]
    env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "python"))
    done = subprocess.run([sys.executable, "-c", python[0]], cwd=work, capture_output=True, text=True, env=env,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout == shown
