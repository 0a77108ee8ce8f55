"""Serving beyond this machine is said plainly: on the console at start, and on the page."""

import pytest

from justin_viser.app import main as entry
from justin_viser.app.network import loopback
from justin_viser.app.probes import CHROMIUM_VARIABLE, find_chromium
from justin_viser.app.status import served_text


@pytest.mark.parametrize(
    "host,local",
    [
        ("127.0.0.1", True),
        ("::1", True),
        ("localhost", True),
        ("0.0.0.0", False),
        ("192.168.1.20", False),
        ("justin.example", False),
    ],
)
def test_loopback_addresses_are_told_apart(host, local):
    assert loopback(host) is local


def test_a_network_host_is_warned_about_before_the_app_starts(monkeypatch, capsys):
    class Started(Exception):
        pass

    def app(*args):
        raise Started

    monkeypatch.setattr(entry, "App", app)
    for host, warned in (("0.0.0.0", True), ("127.0.0.1", False)):
        monkeypatch.setattr("sys.argv", ["justin-viser", "--host", host])
        with pytest.raises(Started):
            entry.main()
        err = capsys.readouterr().err
        assert ("anyone who can reach this address can drive the robot" in err) is warned, err


def test_the_page_says_where_it_is_served():
    assert served_text("http://127.0.0.1:8080") == "Served at http://127.0.0.1:8080: this machine only."
    assert "anyone who can reach this address" in served_text("http://0.0.0.0:8080")


def test_a_chromium_named_by_the_variable_must_exist(monkeypatch, tmp_path):
    monkeypatch.setenv(CHROMIUM_VARIABLE, str(tmp_path / "no-such-browser"))
    with pytest.raises(LookupError, match=CHROMIUM_VARIABLE):
        find_chromium()
    monkeypatch.delenv(CHROMIUM_VARIABLE)
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(LookupError, match="chromium"):
        find_chromium()
