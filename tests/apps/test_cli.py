"""The ``redundancy`` command line: parser, dispatch, ``--version`` and the demo."""

from __future__ import annotations

import argparse
import importlib
import subprocess
import sys
from io import StringIO
from pathlib import Path

import pytest

import redundancy
from redundancy.apps import cli, demo


def test_help_lists_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "usage: redundancy" in out
    for module_name in cli.COMMANDS:
        module = importlib.import_module(module_name)
        assert module.NAME in out
        assert module.HELP.split()[0] in out


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"redundancy {redundancy.__version__}"
    assert cli.package_version() == redundancy.__version__


def test_no_command_prints_usage_and_fails(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main([]) == 2
    assert "usage: redundancy" in capsys.readouterr().err


def test_unknown_command_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main(["no-such-command"])
    assert exc.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_command_modules_provide_the_protocol() -> None:
    names = set()
    for module_name in cli.COMMANDS:
        module = importlib.import_module(module_name)
        assert isinstance(module.NAME, str) and module.NAME
        assert isinstance(module.HELP, str) and isinstance(module.DESCRIPTION, str)
        assert callable(module.configure) and callable(module.run)
        names.add(module.NAME)
    assert len(names) == len(cli.COMMANDS)
    parser = cli.build_parser()
    args = parser.parse_args(["demo", "--duration", "0.5"])
    assert isinstance(args, argparse.Namespace)
    assert args.command == "demo" and args.duration == 0.5


def test_demo_rejects_bad_options(capsys: pytest.CaptureFixture[str]) -> None:
    for bad in (["--duration", "0"], ["--period", "-0.01"], ["--every", "nan"]):
        with pytest.raises(SystemExit) as exc:
            cli.main(["demo", *bad])
        assert exc.value.code == 2
    assert "positive number" in capsys.readouterr().err


def test_demo_prints_every_section(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["demo"]) == 0
    out = capsys.readouterr().out
    robot = redundancy.load_robot()
    # 1. the robot: 23 virtual slots with units and kinds, active coordinates, limits
    assert f"Robot: {robot.name}" in out
    assert f"{robot.n_slots} slots" in out
    table = out.split("Virtual model", 1)[1].split("Active coordinates", 1)[0]
    for slot in robot.slots:
        assert any(
            line.split()[:4] == [str(slot.index), slot.name, slot.unit, slot.kind.value]
            for line in table.splitlines()
        ), slot.name
    assert "lumbar_lower_joint × -1/3, lumbar_upper_joint × 4/3" in out
    assert f"Active coordinates ({robot.n_active}, what the solver moves)" in out
    # 2. forward kinematics in mm and degrees
    assert "Forward kinematics at a comfortable pose" in out
    assert "Control points" in out and "position [mm]" in out
    assert out.count("(defined)") == len(robot.arms)
    points = out.split("Arm points [mm]", 1)[1].split("Redundant coordinates", 1)[0]
    for label in ("S", "E", "W"):
        found = [
            line.split()[0] for line in points.splitlines()[1:] if line.split()[1:2] == [label]
        ]
        assert found == list(robot.arms), label
    assert "Redundant coordinates r(q) (redun_cur_out)" in out
    # 3. the closed loop: a table, converged at the end, no broken guarantee
    assert "Closed loop: DUAL mode 0, 2 s at 10 ms per cycle" in out
    loop = out.split("Closed loop:", 1)[1]
    header = next(line for line in loop.splitlines() if line.strip().startswith("t [s]"))
    assert "err [mm]" in header and "converged" in header and "σmin/σmax" in header
    rows = [line.split() for line in loop.splitlines() if line.strip()[:1].isdigit()]
    assert len(rows) >= 8
    assert rows[-1][1] == "still" and rows[-1][5] == "yes"
    assert all(0.0 < float(r[6]) <= 1.0 for r in rows)
    assert "Converged (0.1 mm, 0.01°)" in out
    assert "PROBLEM" not in out


def test_demo_options_change_the_run() -> None:
    args = argparse.Namespace(duration=0.2, period=0.02, every=0.1)
    stream = StringIO()
    assert demo.run(args, stream) == 0
    text = stream.getvalue()
    assert "0.2 s at 20 ms per cycle" in text
    rows = [
        line
        for line in text.split("Closed loop:", 1)[1].splitlines()
        if line[:3].strip()[:1].isdigit()
    ]
    assert len(rows) == 3  # t = 0.0, 0.1 and the last cycle (0.18 s)


def test_console_entry_points() -> None:
    """``python -m redundancy.apps.cli`` and the installed ``redundancy`` script."""
    runs = [[sys.executable, "-m", "redundancy.apps.cli", "--help"]]
    script = Path(sys.executable).with_name("redundancy")
    if script.exists():
        runs.append([str(script), "--version"])
    for command in runs:
        done = subprocess.run(command, capture_output=True, text=True, timeout=60, check=False)
        assert done.returncode == 0, done.stderr
        assert "redundancy" in done.stdout


@pytest.mark.parametrize("name", ["tiago_dual", "pr2", "tiago_pro"])
def test_demo_on_another_robot(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    """``redundancy demo --robot NAME``: the robot's own slots, its home, its closed loop."""
    assert cli.main(["demo", "--robot", name, "--duration", "0.5", "--every", "0.25"]) == 0
    out = capsys.readouterr().out
    robot = redundancy.load_robot(name)
    assert f"Robot: {robot.name}" in out and f"{robot.n_slots} slots" in out
    table = out.split("Virtual model", 1)[1].split("Active coordinates", 1)[0]
    assert all(slot.name in table for slot in robot.slots)
    assert "PROBLEM" not in out


def test_a_bad_robot_file_is_one_line_not_a_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "mine.yaml"
    arms = "arms: {right: {joints: [a, b, c, d, e, f], hand: h}}\n"
    path.write_text("format: 1\nname: Mine\nurdf: nowhere.urdf\n" + arms)
    assert cli.main(["demo", "--robot", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"redundancy demo: {path}:3: urdf: no URDF file at ")
    assert "Traceback" not in err
