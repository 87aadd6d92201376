"""``--config FILE`` (issue 11 item 5): a command's options in a TOML file, flags on the command line
winning; ``allattitude config example atlas``.  Errors in the file are one stderr line, exit 2.

The options are parsed by the real commands (``make_context`` on the click command typer builds,
or ``allattitude.cli.main``); nothing here starts a sweep or a solve.
"""

from __future__ import annotations

import contextlib
import io
import json
import tomllib
from pathlib import Path

import pytest
import typer.main

from allattitude.cli import app, main
from allattitude.cli._config_file import MIN_OPTIONS, option_example_text, option_keys


def _commands() -> dict[str, object]:
    """'sweep atlas' -> its click command, for every command of the CLI."""
    root = typer.main.get_command(app)
    ctx = root.make_context("allattitude", ["fly"], resilient_parsing=True)
    found: dict[str, object] = {}

    def walk(group, path):
        for name in group.list_commands(ctx):
            cmd = group.get_command(ctx, name)
            if hasattr(cmd, "list_commands"):
                walk(cmd, [*path, name])
            else:
                found[" ".join([*path, name])] = cmd
    walk(root, [])
    return found


COMMANDS = _commands()
WITH_CONFIG = sorted(n for n, c in COMMANDS.items() if any(p.name == "config" for p in c.params))


def _parse(command: str, args: list[str]) -> dict:
    """The parameter values ``allattitude COMMAND ARGS`` would call the command with (not run)."""
    ctx = COMMANDS[command].make_context(command, list(args))
    return ctx.params


def _run(*args: str):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(args))
    return rc, out.getvalue(), err.getvalue()


def _write(tmp_path: Path, text: str, name: str = "opts.toml") -> Path:
    f = tmp_path / name
    f.write_text(text, encoding="utf-8")
    return f


# --- which commands -----------------------------------------------------------------------------

def test_every_command_with_several_options_takes_config():
    for name, cmd in COMMANDS.items():
        n = len([p for p in cmd.params if p.param_type_name == "option" and p.name not in ("help", "config")])
        assert (name in WITH_CONFIG) == (n >= MIN_OPTIONS), (name, n)
    for name in ("fly", "report", "study", "optimize", "sweep atlas", "sweep dispersions", "codegen"):
        assert name in WITH_CONFIG, name
    assert "config example" not in WITH_CONFIG
    # the option is not passed to the command functions (they do not declare it)
    assert all(not next(p for p in COMMANDS[n].params if p.name == "config").expose_value for n in WITH_CONFIG)


def test_config_is_in_the_help(capsys):
    assert main(["sweep", "atlas", "--help"]) == 0
    assert "--config" in capsys.readouterr().out


# --- every option of every command, from the file -----------------------------------------------

_SAMPLES = {bool: None, int: 7, float: 2.5, str: "zz", Path: "p/q"}


def _sample(param):
    """A TOML value for ``param`` other than its default, and what the command receives."""
    ann = param.type_descriptor.annotation
    if param.multiple:
        return ["a", "b"], ["a", "b"]
    if ann is bool:
        v = not bool(param.default)
        return v, v
    v = _SAMPLES[ann]
    return v, Path(v) if ann is Path else v


def _arguments(cmd) -> list[str]:
    return ["x" for p in cmd.params if p.param_type_name == "argument" and p.required]


@pytest.mark.parametrize("command", WITH_CONFIG)
def test_every_option_can_come_from_the_file(command, tmp_path):
    cmd = COMMANDS[command]
    keys = option_keys(cmd)
    toml, expected = [], {}
    for key, p in keys.items():
        v, got = _sample(p)
        toml.append(f"{key} = {json.dumps(v)}")  # JSON scalars and arrays of strings are TOML too
        expected[p.name] = got
    f = _write(tmp_path, "\n".join(toml) + "\n")
    params = _parse(command, [*_arguments(cmd), "--config", str(f)])
    for name, want in expected.items():
        assert params[name] == want, (command, name)
        assert params[name] != next(p for p in cmd.params if p.name == name).default, (command, name)
    assert "config" not in params


@pytest.mark.parametrize("command", WITH_CONFIG)
def test_the_command_line_wins_over_the_file(command, tmp_path):
    cmd = COMMANDS[command]
    keys = option_keys(cmd)
    f = _write(tmp_path, "".join(f"{k} = {json.dumps(_sample(p)[0])}\n" for k, p in keys.items()))
    key, p = next((k, p) for k, p in keys.items() if p.type_descriptor.annotation in (str, Path))
    flag = next(o for o in p.opts if o.startswith("--"))
    for args in ([flag, "cli", "--config", str(f)], ["--config", str(f), flag, "cli"]):  # either order
        params = _parse(command, [*_arguments(cmd), *args])
        want = ["cli"] if p.multiple else Path("cli") if p.type_descriptor.annotation is Path else "cli"
        assert params[p.name] == want, (command, key)


def test_without_config_the_defaults_are_unchanged():
    params = _parse("sweep atlas", ["p", "--grid", "a=1,2"])
    assert params["workers"] is None and params["warm_start"] is True and params["out"] == Path("atlas-out")


def test_dashes_or_underscores_and_a_bom(tmp_path):
    f = tmp_path / "o.toml"
    f.write_bytes(b"\xef\xbb\xbfchunk-size = 10\nsamples = 5\n")  # a byte-order mark, as some editors write
    params = _parse("sweep dispersions", ["s.toml", "--config", str(f)])
    assert params["chunk_size"] == 10 and params["samples"] == 5  # --samples is required: the file gives it
    f.write_text("chunk_size = 10\nsamples = 5\nfigures = false\n")
    params = _parse("sweep dispersions", ["s.toml", "--config", str(f), "--figures"])
    assert params["chunk_size"] == 10 and params["figures"] is True


def test_an_int_for_a_float_option(tmp_path):
    f = _write(tmp_path, "duration = 20\n")
    params = _parse("study", ["shin2006", "--out", "o", "--config", str(f)])
    assert params["duration"] == 20.0 and isinstance(params["duration"], float)


# --- errors: one line, exit 2, before any work ---------------------------------------------------

ATLAS_VALID = "valid: figures, grid, method, nodes, out, refine, scheduler, warm_start, workers"


@pytest.mark.parametrize("text, message", [
    ('workers = 2\ncolour = "red"\n',
     f"colour: unknown key (not an option of 'allattitude sweep atlas'); {ATLAS_VALID}"),
    ("[sweep.atlas]\nworkers = 2\n", f"sweep: unknown key (not an option of 'allattitude sweep atlas'); {ATLAS_VALID}"),
    ('config = "other.toml"\n', "config: unknown key"),
    ('workers = "2"\n', "workers: expected an integer, got string '2'"),
    ("workers = 2.5\n", "workers: expected an integer, got number 2.5"),
    ("workers = true\n", "workers: expected an integer, got boolean true"),
    ('warm_start = "no"\n', "warm_start: expected true or false, got string 'no'"),
    ("warm-start = 0\n", "warm-start: expected true or false, got number 0"),
    ("out = 5\n", "out: expected a path (a string), got number 5"),
    ('grid = "speed_mps=150:350:6"\n', "grid: expected an array (a string for each --grid), got string"),
    ('grid = ["speed_mps=150:350:6", 3]\n', "grid[1]: expected a string, got number 3"),
    ("method = { a = 1 }\n", "method: expected a string, got table"),
    ("warm_start = true\nwarm-start = false\n", "warm-start: given twice (also as warm_start)"),
    ("workers = \n", "invalid TOML: Invalid value (at line 1, column 11)"),
])
def test_bad_file_contents(text, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    f = _write(tmp_path, text)
    rc, out, err = _run("sweep", "atlas", "min-time-reversal", "--config", str(f), "--out", "o")
    assert rc == 2 and out == ""
    assert err.splitlines() == [err.rstrip("\n")] and "Traceback" not in err
    assert err.startswith(f"allattitude: error: {f}: {message}"), err
    assert not (tmp_path / "o").exists()


def test_unreadable_files(tmp_path):
    cases = [
        (tmp_path / "missing.toml", "cannot read options file (No such file or directory)"),
        (tmp_path, "not a regular file (a directory); give the options file's path"),
    ]
    (tmp_path / "latin1.toml").write_bytes(b'method = "\xe9"\n')
    cases.append((tmp_path / "latin1.toml", "not UTF-8 text"))
    for f, message in cases:
        rc, out, err = _run("fly", "--config", str(f))
        assert rc == 2 and out == "" and len(err.splitlines()) == 1, err
        assert err.startswith(f"allattitude: error: {f}: {message}"), err


def test_a_missing_file_name_is_a_usage_error():
    rc, _, err = _run("report", "--config")
    assert rc == 2 and len(err.splitlines()) == 1 and "--config" in err


def test_file_values_go_through_the_commands_own_checks(tmp_path):
    f = _write(tmp_path, "refine = -1\n")
    rc, _, err = _run("optimize", "min-time-climb", "--config", str(f))
    assert (rc, err) == (2, "allattitude: error: --refine: must be >= 0, got -1\n")
    f = _write(tmp_path, 'grid = ["speed_mps=1:2"]\n')  # parse_grid's own message, before any cluster
    rc, _, err = _run("sweep", "atlas", "min-time-reversal", "--config", str(f), "--out", str(tmp_path / "o"))
    assert rc == 2 and "--grid 'speed_mps=1:2'" in err and len(err.splitlines()) == 1


def test_a_command_without_config_refuses_it():
    rc, _, err = _run("config", "example", "atlas", "--config", "x.toml")
    assert rc == 2 and "No such option: --config" in err


# --- the atlas example -------------------------------------------------------------------------

def test_atlas_example_is_printed_exactly(capsys):
    assert main(["config", "example", "atlas"]) == 0
    cap = capsys.readouterr()
    text = option_example_text("atlas")
    assert cap.out == text and cap.err == ""
    assert text.lstrip().startswith("#") and text.endswith("\n") and "\r" not in text
    assert text == (Path(__file__).resolve().parents[1] / "src/allattitude/examples/atlas.toml").read_text()


def test_atlas_example_names_every_option():
    """Each option of `sweep atlas` is in the example, set or commented out (scheduler: a cluster address)."""
    text = option_example_text("atlas")
    keys = set(option_keys(COMMANDS["sweep atlas"]))
    assert set(tomllib.loads(text)) == keys - {"scheduler"}
    assert '# scheduler = "tcp://' in text
    assert tomllib.loads(text.replace("# scheduler", "scheduler"))["scheduler"].startswith("tcp://")


class _Stop(Exception):
    """Raised by the stand-in atlas: the options arrived, no sweep runs."""


def test_atlas_example_runs_through_sweep_atlas(tmp_path, monkeypatch, capsys):
    import importlib

    atlas_module = importlib.import_module("allattitude.sweep.atlas")  # the package exports a function of that name

    seen = {}

    def fake_atlas(problem, grid, **kw):
        seen.update(problem=problem, grid=grid, **kw)
        raise _Stop()

    monkeypatch.setattr(atlas_module, "atlas", fake_atlas)
    monkeypatch.chdir(tmp_path)
    assert main(["config", "example", "atlas"]) == 0
    f = tmp_path / "atlas.toml"
    f.write_text(capsys.readouterr().out)  # what a user gets with `> atlas.toml`
    with pytest.raises(_Stop):
        main(["sweep", "atlas", "min-time-reversal", "--config", str(f)])
    assert seen["problem"] == "min-time-reversal"
    assert seen["grid"] == ["speed_mps=150:350:6", "h_m=1000:9000:4"]
    assert seen["solver"] == {"method": "collocation", "nodes": 40, "refine": 2}
    assert seen["warm_start"] is True and seen["workers"] == 2 and seen["scheduler"] is None
    assert Path(seen["out"]).name.startswith(".atlas-out.tmp-")  # out = "atlas-out": written beside it
    assert not (tmp_path / "atlas-out").exists()  # the interrupted run left nothing

    seen.clear()
    with pytest.raises(_Stop):
        main(["sweep", "atlas", "min-time-reversal", "--config", str(f), "--grid", "h_m=2000,3000",
              "--workers", "1", "--no-warm-start", "--nodes", "12", "--out", "mine"])
    assert seen["grid"] == ["h_m=2000,3000"]  # a --grid on the command line replaces the file's grid
    assert seen["solver"] == {"method": "collocation", "nodes": 12, "refine": 2}
    assert seen["warm_start"] is False and seen["workers"] == 1 and Path(seen["out"]).name.startswith(".mine.tmp-")


def test_fly_from_an_options_file(tmp_path, monkeypatch, capsys):
    """A whole command run from a file: the scenario, the output folder and the formats in it, and
    --formulation on the command line over the file's."""
    monkeypatch.chdir(tmp_path)
    assert main(["config", "example", "scenario"]) == 0
    (tmp_path / "s.toml").write_text(capsys.readouterr().out)
    f = _write(tmp_path, 'scenario = "s.toml"\nout = "flown"\nformat = "csv,kml"\nformulation = "euler"\n',
               "fly.toml")
    assert main(["fly", "--config", str(f), "--formulation", "quaternion"]) == 0
    summary = json.loads((tmp_path / "flown/summary.json").read_text())
    assert summary["formulation"] == "quaternion"
    assert (tmp_path / "flown/trajectory.kml").is_file()
