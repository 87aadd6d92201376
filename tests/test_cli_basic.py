import subprocess
import sys

from allattitude import __version__
from allattitude.cli import main


def test_version(capsys):
    assert main(["--version"]) == 0
    assert __version__ in capsys.readouterr().out


def test_help(capsys):
    assert main(["--help"]) == 0
    assert "allattitude" in capsys.readouterr().out.lower()


def test_unknown_command_is_exit_2_without_traceback():
    p = subprocess.run([sys.executable, "-m", "allattitude", "no-such-command"], capture_output=True, text=True)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
