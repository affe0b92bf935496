"""Today's elements on request (issue 12, item 4): CelesTrak's GP query, its cache and its errors.

Every test runs against ``tests/gp_server.py``, a server of the tests' own on 127.0.0.1 that
answers from recorded files; no outside network.  The cache lives in a temporary
``XDG_CACHE_HOME``.
"""

from __future__ import annotations

import datetime as dt
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cbers_srp import celestrak
from cbers_srp.celestrak import CACHE_MAX_AGE_S, FetchError, fetch_gp, gp_url
from cbers_srp.tle import REAL_TLE_PATHS, read_tles

from clirun import run  # the CLI in this process, and what it wrote
from gp_server import DATA, HOSTILE_NAMES, GpServer

UTC = dt.UTC


@pytest.fixture()
def server(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    with GpServer() as s:
        monkeypatch.setenv("CBERS_SRP_GP_URL", s.url("ok"))
        yield s


def test_the_default_url_is_celestraks_gp_query(monkeypatch):
    monkeypatch.delenv("CBERS_SRP_GP_URL", raising=False)
    assert gp_url(44883) == "https://celestrak.org/NORAD/elements/gp.php?CATNR=44883&FORMAT=json"
    monkeypatch.setenv("CBERS_SRP_GP_URL", "http://127.0.0.1:9/x/gp.php")
    assert gp_url("512345") == "http://127.0.0.1:9/x/gp.php?CATNR=512345&FORMAT=json"
    for bad in (0, -1, 10 ** 9, "abc", True, 1.5):
        with pytest.raises(ValueError, match="^norad: "):
            gp_url(bad)


def test_fetch_gives_the_answer_and_caches_it_for_two_hours(server, tmp_path):
    got = fetch_gp(44883)
    assert not got.from_cache and got.text == (DATA / "CATNR-44883.json").read_text().strip()
    (es,) = read_tles(got.text)
    assert es == read_tles(REAL_TLE_PATHS["cbers4a"])[-1]  # the latest real set
    assert got.path.parent == tmp_path / "cache" / "cbers-srp" / "gp"
    assert sum(server.hits.values()) == 1
    # Within 2 hours: from the cache, no query.
    later = got.fetched_at + dt.timedelta(seconds=CACHE_MAX_AGE_S - 1)
    again = fetch_gp(44883, now=later)
    assert again.from_cache and again.text == got.text and sum(server.hits.values()) == 1
    # After 2 hours: asked again.
    fresh = fetch_gp(44883, now=got.fetched_at + dt.timedelta(seconds=CACHE_MAX_AGE_S + 1))
    assert not fresh.from_cache and sum(server.hits.values()) == 2
    # Another object is another query.
    fetch_gp(512345)
    assert sum(server.hits.values()) == 3


def test_the_cached_answer_is_never_rewritten(server):
    got = fetch_gp(44883)
    before = got.path.read_bytes()
    fetch_gp(44883, now=got.fetched_at + dt.timedelta(hours=3))
    assert got.path.read_bytes() == before
    assert celestrak.load_answer(got.path).url == got.url


@pytest.mark.parametrize("mode, words", [
    ("status/503", "HTTP 503"),
    ("status/404", "HTTP 404"),
    ("status/403", "HTTP 403"),
    ("empty", "HTTP 200 with an empty answer"),
    ("html", "HTTP 200 but the answer is not OMM JSON (it starts '<html>"),
    ("deep", "HTTP 200 but the answer is not OMM JSON (it starts '[[[["),
])
def test_a_bad_answer_stops_with_the_status_and_the_url_and_is_not_retried(server, monkeypatch,
                                                                          mode, words):
    monkeypatch.setenv("CBERS_SRP_GP_URL", server.url(mode))
    url = gp_url(44883)
    with pytest.raises(FetchError) as info:
        fetch_gp(44883)
    msg = str(info.value)
    assert msg.startswith(url[:20]) and words in msg and "\n" not in msg
    assert sum(server.hits.values()) == 1  # no retry loop
    # Asked again at once: no query; the error says when it may be asked again.
    with pytest.raises(FetchError, match="asks for 2 h between queries: not again before"):
        fetch_gp(44883)
    assert sum(server.hits.values()) == 1


def test_an_unknown_number_is_no_gp_data(server):
    with pytest.raises(FetchError, match="not OMM JSON \\(it starts 'No GP data found'\\)"):
        fetch_gp(99999)


def test_no_network_says_so_and_points_to_tle(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    # the discard port: the connection is refused
    monkeypatch.setenv("CBERS_SRP_GP_URL", "http://127.0.0.1:9/NORAD/elements/gp.php")
    with pytest.raises(FetchError) as info:
        fetch_gp(44883)
    msg = str(info.value)
    assert msg.startswith("cannot reach 127.0.0.1:9") and "no network?" in msg and "--tle FILE" in msg


def test_an_unwritable_cache_is_a_clear_error(server, monkeypatch, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    with pytest.raises(FetchError, match="cannot write the cache folder .* set XDG_CACHE_HOME"):
        fetch_gp(44883)
    assert sum(server.hits.values()) == 0


# --------------------------------------------------------------------------- the CLI


def test_cli_fetch_to_stdout_and_to_a_file(server, capsys, tmp_path):
    rc, out, err = run(["fetch", "44883"], capsys)
    assert rc == 0 and err == ""
    assert json.loads(out) == json.loads((DATA / "CATNR-44883.json").read_text())
    f = tmp_path / "cbers4a.json"
    rc, out, err = run(["fetch", "44883", "-o", f], capsys)
    assert rc == 0 and err == "" and f.read_text() == (DATA / "CATNR-44883.json").read_text()
    assert out.startswith(f"cbers-srp fetch: wrote {f}: CBERS 4A (NORAD 44883)")
    assert "from the cache" in out and sum(server.hits.values()) == 1


def test_cli_fetch_errors_are_one_line(server, capsys, monkeypatch, tmp_path):
    rc, out, err = run(["fetch", "12x"], capsys)
    assert rc == 2 and "NORAD catalogue number" in err and len(err.splitlines()) == 1
    monkeypatch.setenv("CBERS_SRP_GP_URL", server.url("status/500"))
    rc, out, err = run(["fetch", "44883"], capsys)
    assert rc == 2 and out == "" and len(err.splitlines()) == 1
    assert err.startswith("cbers-srp: error: fetch 44883: http://127.0.0.1:") and "HTTP 500" in err
    monkeypatch.setenv("CBERS_SRP_GP_URL", server.url("ok"))
    rc, _, err = run(["fetch", "44883", "-o", tmp_path / "no" / "such" / "dir" / "f.json"], capsys)
    assert rc == 2 and "cannot write the file" in err and len(err.splitlines()) == 1


def test_simulate_norad_runs_on_the_fetched_elements(server, capsys, tmp_path):
    rc, out, err = run(["simulate", "--norad", "44883", "--no-figures", "--step", "60",
                        "--out", tmp_path / "o"], capsys)
    assert rc == 0, err
    assert "CelesTrak's GP data (http://127.0.0.1:" in out and "OMM (JSON)" in out
    rc2, out2, err2 = run(["simulate", "--tle", REAL_TLE_PATHS["cbers4a"], "--no-figures",
                           "--step", "60", "--out", tmp_path / "t"], capsys)
    assert rc2 == 0
    a = (tmp_path / "o" / "torque.csv").read_text()
    b = (tmp_path / "t" / "torque.csv").read_text()
    assert a == b  # the same elements: the same file, byte for byte
    rc, _, err = run(["simulate", "--norad", "44883", "--tle", "x", "--out", tmp_path / "z"], capsys)
    assert rc == 2 and "not allowed with argument" in err
    rc, _, err = run(["simulate", "--norad", "44883", "--sat", "x", "--out", tmp_path / "z"], capsys)
    assert rc == 2 and "--sat: not with --norad" in err
    # ASCII digits only, as every number of the command line ('44883' in Arabic-Indic digits
    # was read as 44883 by str.isdigit and int).
    for text in ("\u0664\u0664\u0668\u0668\u0663", "44_883", "0", "1000000000"):
        rc, _, err = run(["simulate", "--norad", text, "--out", tmp_path / "z"], capsys)
        assert rc == 2 and "expected a NORAD catalogue number (1-999999999)" in err, err


def test_simulate_norad_without_network_is_one_line(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv("CBERS_SRP_GP_URL", "http://127.0.0.1:9/gp.php")
    rc, out, err = run(["simulate", "--norad", "44883", "--out", tmp_path / "o"], capsys)
    assert rc == 2 and out == "" and len(err.splitlines()) == 1
    assert "no network?" in err and "--tle FILE" in err


def test_fetch_as_a_console_command(server, tmp_path):
    r = subprocess.run([sys.executable, "-m", "cbers_srp", "fetch", "512345"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    (es,) = read_tles(r.stdout)
    assert es.norad_id == 512345 and es.line1 is None
    assert Path(celestrak.cache_dir()).is_dir()


# --------------------------------------------------------------------------- issue 23, item 3


def _one_line(err: str) -> str:
    """The one error line of the CLI's stderr: under 200 characters, no traceback."""
    assert len(err.splitlines()) == 1 and len(err) < 201 and "Traceback" not in err, err
    assert err.startswith("cbers-srp: error: "), err
    return err


def _cache_files(tmp_path) -> list[str]:
    folder = tmp_path / "cache" / "cbers-srp" / "gp"
    return sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []


@pytest.mark.parametrize("bad, words", [
    ("http://exa mple.org/gp.php", "a space"),
    ("http://127.0.0.1/gp.php\r\nX-Injected: 1", "a control"),
    ("http://127.0.0.1/gp.php\nX: 1", "a control"),
    ("http://[::1/gp.php", "not a URL (Invalid IPv6 URL)"),
    ("celestrak.org/NORAD/elements/gp.php", "no scheme"),
    ("ftp://celestrak.org/gp.php", "the scheme ftp:// is not http or https"),
    ("file:///etc/passwd", "the scheme file:// is not http or https"),
    ("http://127.0.0.1:99999/gp.php", "not a URL (Port out of range"),
    ("http:///gp.php", "no host name"),
    ("http://celestrak.org/gp.php#x", "a '#'"),
])
def test_a_bad_gp_url_is_one_line_naming_the_variable(server, capsys, monkeypatch, tmp_path,
                                                      bad, words):
    monkeypatch.setenv("CBERS_SRP_GP_URL", bad)
    with pytest.raises(FetchError, match="^CBERS_SRP_GP_URL ") as info:
        fetch_gp(44883)
    assert words in str(info.value) and "give an http(s) URL" in str(info.value)
    rc, out, err = run(["fetch", "44883"], capsys)
    assert rc == 2 and out == "" and "CBERS_SRP_GP_URL" in _one_line(err) and words in err
    rc, out, err = run(["simulate", "--norad", "44883", "--out", tmp_path / "o"], capsys)
    assert rc == 2 and "CBERS_SRP_GP_URL" in _one_line(err)
    assert sum(server.hits.values()) == 0 and _cache_files(tmp_path) == []


@pytest.mark.parametrize("mode, words", [
    ("raw/nothttp", "the reply is not HTTP (it starts 'SSH-2.0-OpenSSH_9.6\\r\\n')"),
    ("raw/badstatus", "a bad HTTP status line 'HTTP/1.1 OK fine"),
    ("raw/headers", "got more than 100 headers"),
    ("raw/bigheader", "got more than 65536 bytes when reading header line"),
    ("raw/chunk", "the answer ends early"),
    ("raw/short", "the answer ends early"),
    ("reset", "reset the connection"),
    ("close", "closed the connection without an answer"),
])
def test_a_broken_reply_is_one_line_and_counts_for_the_two_hours(server, capsys, monkeypatch,
                                                                 tmp_path, mode, words):
    monkeypatch.setenv("CBERS_SRP_GP_URL", server.url(mode))
    rc, out, err = run(["fetch", "44883", "-o", tmp_path / "x.json"], capsys)
    assert rc == 2 and out == "" and words in _one_line(err)
    assert "not retried; next query in 2 h" in err
    assert sum(server.hits.values()) == 1 and not (tmp_path / "x.json").exists()
    # Within 2 hours: not asked again; the line says what happened and when it may be.
    for argv in (["fetch", "44883"], ["simulate", "--norad", "44883", "--out", tmp_path / "o"]):
        rc, out, err = run(argv, capsys)
        assert rc == 2 and "failed (" in _one_line(err) and "not again before" in err
    assert sum(server.hits.values()) == 1
    later = dt.datetime.now(UTC) + dt.timedelta(seconds=CACHE_MAX_AGE_S + 1)
    monkeypatch.setenv("CBERS_SRP_GP_URL", server.url("ok"))
    assert fetch_gp(44883, now=later).text  # another URL: its own query


def test_no_network_counts_for_the_two_hours(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv("CBERS_SRP_GP_URL", "http://127.0.0.1:9/NORAD/elements/gp.php")
    with pytest.raises(FetchError, match="^cannot reach 127.0.0.1:9 .*next query in 2 h"):
        fetch_gp(44883)
    with pytest.raises(FetchError, match=r"^127.0.0.1:9 failed \(.*\) at .* not again before"):
        fetch_gp(44883)


@pytest.mark.parametrize("mode, target", [("redirect", "http://localhost:"),
                                          ("loop", "http://127.0.0.1:")])
def test_a_redirect_is_refused_with_its_status_and_target(server, capsys, monkeypatch, tmp_path,
                                                          mode, target):
    monkeypatch.setenv("CBERS_SRP_GP_URL", server.url(mode))
    rc, out, err = run(["fetch", "44883"], capsys)
    assert rc == 2 and out == "" and f"HTTP 302 redirect to '{target}" in _one_line(err)
    assert "not followed" in err
    assert sum(server.hits.values()) == 1  # a loop too: one request
    # Nothing cached as an answer under the first URL; not asked again within 2 hours.
    assert not [n for n in _cache_files(tmp_path) if n.endswith(".json") and "meta" not in n]
    with pytest.raises(FetchError, match="failed \\(HTTP 302 redirect to .*not again before"):
        fetch_gp(44883)
    assert sum(server.hits.values()) == 1


def test_a_dripping_server_is_cut_off_at_the_deadline(server, tmp_path):
    env = {**os.environ, "CBERS_SRP_GP_URL": server.url("drip"), "CBERS_SRP_FETCH_TIMEOUT_S": "1"}
    # The subprocess's timeout bounds this test: without the deadline the answer takes
    # about 150 s (600 bytes at 4 per second).
    r = subprocess.run([sys.executable, "-m", "cbers_srp", "fetch", "44883"], env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stdout == ""
    assert "no complete answer within 1 s (CBERS_SRP_FETCH_TIMEOUT_S)" in _one_line(r.stderr)
    env["CBERS_SRP_GP_URL"] = server.url("silent")  # a server that never answers
    r = subprocess.run([sys.executable, "-m", "cbers_srp", "fetch", "44883"], env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "no complete answer within 1 s" in _one_line(r.stderr)
    assert sum(server.hits.values()) == 2


@pytest.mark.parametrize("value", ["inf", "1e300", "0", "-1", "nan", "abc", "1_0", "86401"])
def test_a_bad_timeout_variable_is_one_line_naming_it_and_the_range(server, capsys, monkeypatch,
                                                                    tmp_path, value):
    monkeypatch.setenv("CBERS_SRP_FETCH_TIMEOUT_S", value)
    rc, _, err = run(["fetch", "44883"], capsys)
    assert rc == 2 and "CBERS_SRP_FETCH_TIMEOUT_S=" in _one_line(err)
    assert "greater than 0 and at most 86400" in err and sum(server.hits.values()) == 0
    with pytest.raises(ValueError, match="^timeout_s: expected seconds"):
        fetch_gp(44883, timeout_s=float(value) if value != "abc" and "_" not in value else value)
    # The read timeout of pipes and FIFOs (inputs.py): inf and 1e300 gave OverflowError.
    monkeypatch.delenv("CBERS_SRP_FETCH_TIMEOUT_S")
    monkeypatch.setenv("CBERS_SRP_READ_TIMEOUT_S", value)
    fifo = tmp_path / "elements.fifo"
    os.mkfifo(fifo)
    rc, _, err = run(["simulate", "--tle", fifo, "--out", tmp_path / "o"], capsys)
    assert rc == 2 and "CBERS_SRP_READ_TIMEOUT_S=" in _one_line(err)
    assert "greater than 0 and at most 86400" in err


def test_four_fetches_at_once_make_one_request(server):
    import concurrent.futures

    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda _: fetch_gp(44883), range(4)))
    assert sum(server.hits.values()) == 1
    assert sorted(g.from_cache for g in got) == [False, True, True, True]
    assert len({g.text for g in got}) == 1


# --------------------------------------------------------------------------- the cache


def test_a_cache_folder_others_can_write_is_not_used(server, monkeypatch, tmp_path):
    old = os.umask(0o002)  # a umask that lets the group write (Debian's user groups)
    try:
        got = fetch_gp(44883)
    finally:
        os.umask(old)
    folder = got.path.parent
    assert folder.stat().st_mode & 0o777 == 0o700 and folder.parent.stat().st_mode & 0o777 == 0o700
    assert all(p.stat().st_mode & 0o077 == 0 for p in folder.iterdir())  # 0600 files
    for where in (folder, folder.parent):
        mode = where.stat().st_mode & 0o777
        where.chmod(0o777)
        try:
            with pytest.raises(FetchError, match="can be written by others \\(mode 777\\); not "
                                                 "used: chmod go-w it") as info:
                fetch_gp(44883)
            assert len(str(info.value)) < 170
        finally:
            where.chmod(mode)
    assert sum(server.hits.values()) == 1
    # Not the user's: (as root, by pretending to be another user).
    uid = os.geteuid()
    with monkeypatch.context() as m:
        m.setattr(os, "geteuid", lambda: uid + 1)
        with pytest.raises(FetchError, match=f"belongs to uid {uid}, not to you"):
            fetch_gp(44883)
    assert fetch_gp(44883).from_cache


def test_a_cache_file_others_can_write_is_not_used(server, capsys, tmp_path):
    got = fetch_gp(44883)
    meta = next(got.path.parent.glob("gp-44883-*.meta.json"))
    for path in (got.path, meta):
        path.chmod(0o666)
        rc, out, err = run(["fetch", "44883"], capsys)
        assert rc == 2 and f"{path.name} can be written by others" in _one_line(err)
        assert "not used: delete it" in err
        path.chmod(0o600)
    # A planted answer (a symbolic link to a file of someone else's) is not followed.
    got.path.unlink()
    other = tmp_path / "planted.json"
    other.write_text(got.text)
    got.path.symlink_to(other)
    with pytest.raises(FetchError, match="is a symbolic link; not used: delete it"):
        fetch_gp(44883)
    assert sum(server.hits.values()) == 1


def test_a_damaged_cached_answer_names_its_file_and_is_replaced_at_the_next_query(server,
                                                                                    capsys):
    got = fetch_gp(44883)
    good = got.path.read_bytes()
    got.path.write_bytes(b'[{"OBJECT_NAME": "CBERS 4A", "NORAD_CAT_ID": 4')  # cut off
    rc, out, err = run(["fetch", "44883"], capsys)
    assert rc == 2 and got.path.name in _one_line(err)
    assert "the cached answer" in err and "is damaged" in err and "replaced by the query after" in err
    assert sum(server.hits.values()) == 1
    fresh = fetch_gp(44883, now=got.fetched_at + dt.timedelta(seconds=CACHE_MAX_AGE_S + 1))
    assert not fresh.from_cache and fresh.path == got.path and got.path.read_bytes() == good
    assert sum(server.hits.values()) == 2
    assert fetch_gp(44883, now=fresh.fetched_at + dt.timedelta(seconds=1)).from_cache
    with pytest.raises(FetchError, match="the cached GP answer .* cannot be used"):
        got.path.write_bytes(b"x")
        celestrak.load_answer(got.path)


# --------------------------------------------------------------------------- fetch -o


def _unix_socket(path):
    import socket

    s = socket.socket(socket.AF_UNIX)
    s.bind(str(path))
    return s


def test_fetch_o_refuses_what_is_not_a_file_and_leaves_it_untouched(server, capsys, tmp_path):
    import stat

    fifo = tmp_path / "f.fifo"
    os.mkfifo(fifo)
    folder = tmp_path / "d"
    folder.mkdir()
    sock = _unix_socket(tmp_path / "s.sock")
    try:
        for path, what, kind in [(Path("/dev/null"), "a character device", stat.S_ISCHR),
                                 (Path("/dev/full"), "a character device", stat.S_ISCHR),
                                 (fifo, "a FIFO (named pipe)", stat.S_ISFIFO),
                                 (tmp_path / "s.sock", "a socket", stat.S_ISSOCK),
                                 (folder, "a folder", stat.S_ISDIR)]:
            before = path.stat()
            rc, out, err = run(["fetch", "44883", "-o", path], capsys)
            assert rc == 2 and out == "" and f"is {what}, not a file" in _one_line(err)
            after = path.stat()
            assert kind(after.st_mode) and (after.st_ino, after.st_rdev) == (before.st_ino,
                                                                             before.st_rdev)
    finally:
        sock.close()
    assert list(folder.iterdir()) == [] and sum(server.hits.values()) == 0  # nothing asked


def test_fetch_o_writes_through_a_temporary_file_and_a_rename(server, capsys, monkeypatch,
                                                              tmp_path):
    f = tmp_path / "cbers4a.json"
    f.write_text("old")
    link = tmp_path / "hard-link"
    os.link(f, link)  # written in place, the link would change too
    renames = []
    real = os.replace
    monkeypatch.setattr(os, "replace", lambda a, b: (renames.append((a, b)), real(a, b))[1])
    rc, out, err = run(["fetch", "44883", "-o", f], capsys)
    assert rc == 0 and err == "" and f.read_text() == (DATA / "CATNR-44883.json").read_text()
    assert link.read_text() == "old"
    (src, dst), = [(a, b) for a, b in renames if Path(b) == f]
    assert Path(src).parent == f.parent and Path(src).name.startswith(".cbers4a.json.")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cache", "cbers4a.json", "hard-link"]


def test_fetch_writes_the_one_object_asked_for(server, capsys, monkeypatch, tmp_path):
    monkeypatch.setenv("CBERS_SRP_GP_URL", server.url("several"))
    f = tmp_path / "one.json"
    rc, out, err = run(["fetch", "44883", "-o", f], capsys)
    assert rc == 0 and err == ""
    (record,) = json.loads(f.read_text())
    assert record == json.loads((DATA / "CATNR-44883.json").read_text())[0]
    rc, out, err = run(["fetch", "44883"], capsys)
    assert rc == 0 and [r["NORAD_CAT_ID"] for r in json.loads(out)] == [44883]
    # The README's next step: simulate --tle FILE without --sat.
    rc, out, err = run(["simulate", "--tle", f, "--no-figures", "--step", "60",
                        "--out", tmp_path / "o"], capsys)
    assert rc == 0, err


def test_fetch_shows_a_hostile_name_as_data(server, capsys, monkeypatch, tmp_path):
    """Names are data (issue 23): a name of markup, a formula and mathtext is written and
    shown as it came; a name with a terminal escape and a bell is refused in one line that
    shows them as escapes, and nothing is written."""
    monkeypatch.setenv("CBERS_SRP_GP_URL", server.url("hostile/0"))
    f = tmp_path / "hostile.json"
    rc, out, err = run(["fetch", "44883", "-o", f], capsys)
    assert rc == 0 and err == "" and f"wrote {f}: {HOSTILE_NAMES[0]} (NORAD 44883)" in out
    (record,) = json.loads(f.read_text())
    assert record["OBJECT_NAME"] == HOSTILE_NAMES[0]
    monkeypatch.setenv("CBERS_SRP_GP_URL", server.url("hostile/1"))
    g = tmp_path / "controls.json"
    rc, out, err = run(["fetch", "44883", "-o", g], capsys)
    assert rc == 2 and out == "" and not g.exists()
    assert err.count("\n") == 1 and "\x1b" not in err and "\x07" not in err
    assert "\\x1b[2J\\x07" in err


def test_object_json_takes_the_latest_record_of_the_object():
    (rec,) = json.loads((DATA / "CATNR-44883.json").read_text())
    older = {**rec, "EPOCH": "2026-01-01T00:00:00.000000"}
    (other,) = json.loads((DATA / "CATNR-512345.json").read_text())
    text = json.dumps([older, other, rec, older])
    assert json.loads(celestrak.object_json(text, 44883)) == [rec]
    assert json.loads(celestrak.object_json(text, "512345")) == [other]
    single = (DATA / "CATNR-44883.json").read_text()
    assert celestrak.object_json(single, 44883) == single  # the answer as it came
    with pytest.raises(ValueError, match="no OMM record of NORAD 1234"):
        celestrak.object_json(text, 1234)


def test_https_is_verified(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.delenv("SSL_CERT_FILE", raising=False)
    with GpServer(tls=True) as server:
        monkeypatch.setenv("CBERS_SRP_GP_URL", server.url("ok"))
        # A certificate nobody vouches for: one line, nothing read from it.
        with pytest.raises(FetchError, match=r"TLS failed \(CERTIFICATE_VERIFY_FAILED: self"):
            fetch_gp(44883)
        # Trusted (SSL_CERT_FILE names it): the answer, by https.
        monkeypatch.setenv("SSL_CERT_FILE", str(DATA / "loopback-tls.crt"))
        later = dt.datetime.now(UTC) + dt.timedelta(seconds=CACHE_MAX_AGE_S + 1)
        got = fetch_gp(44883, now=later)
        assert got.text == (DATA / "CATNR-44883.json").read_text().strip()
        assert got.url.startswith("https://127.0.0.1:") and sum(server.hits.values()) == 1


def test_a_damaged_cache_record_never_leads_elsewhere(server, capsys, tmp_path):
    got = fetch_gp(44883)
    other = fetch_gp(512345)
    meta = next(got.path.parent.glob("gp-44883-*.meta.json"))
    record = json.loads(meta.read_text())
    for bad in (other.path.name, "/etc/passwd", "../../passwd"):
        meta.write_text(json.dumps({**record, "file": bad}))
        rc, out, err = run(["fetch", "44883"], capsys)
        assert rc == 2 and "is damaged (not a cached answer's name)" in _one_line(err)
    # A file name is taken as a name in the cache folder, never as a path elsewhere.
    meta.write_text(json.dumps({**record, "file": f"../../../gp/{got.path.name}"}))
    assert fetch_gp(44883).path == got.path
    meta.write_text("{not json")  # an unreadable record: asked again, and written anew
    assert not fetch_gp(44883).from_cache and json.loads(meta.read_text())["status"] == 200
    assert sum(server.hits.values()) == 3


def test_no_home_folder_is_one_line(monkeypatch, capsys):
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)

    def no_home():
        raise RuntimeError("Could not determine home directory.")

    monkeypatch.setattr(Path, "home", no_home)
    rc, out, err = run(["fetch", "44883"], capsys)
    assert rc == 2 and "set XDG_CACHE_HOME to a folder of yours" in _one_line(err)
