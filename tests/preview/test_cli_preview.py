"""`fray preview` on the command line: its errors, its token, a real run stopped by Ctrl-C."""

import os
import signal
import subprocess
import sys
import urllib.request

import pytest

from fray.cli import main
from fray.preview.server import access_token


@pytest.mark.parametrize("argv, message", [
    (["nosuchscene"], "no scene named 'nosuchscene'"),
    (["showcase", "--port", "70000"], "port 70000 out of range"),
    (["showcase", "--set", "x"], "--set expects key=value"),
    (["showcase", "--tev", "h:x"], "--tev: tev address 'h:x': the port must be a number"),
])
def test_errors_are_one_line(argv, message, capsys):
    assert main(["preview", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_token_only_off_loopback():
    assert access_token("127.0.0.1") is None and access_token("::1") is None
    a, b = access_token("0.0.0.0"), access_token("192.168.1.9")
    assert len(a) >= 24 and a != b


def test_serves_until_ctrl_c(scene_file):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "fray.cli", "preview", str(scene_file),
                             "--port", "0", "-W", "16", "-H", "12", "--spp", "1"],
                            stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stderr.readline()
        assert line.startswith(f"fray preview: {scene_file} at http://127.0.0.1:")
        url = line.rsplit(" at ", 1)[1].strip()
        with urllib.request.urlopen(url, timeout=30) as r:
            assert r.status == 200 and b"<canvas" in r.read()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(60) == 0
        assert "fray preview: stopped" in proc.stderr.read()
    finally:
        proc.kill()
