"""The store: SQLite WAL (kill -9 loses no committed diagnosis), paging, PostgreSQL."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.service.store import DiagnosisRecord, Store, StoreError, sqlite_url

from .conftest import free_port


def rec(i: int, state: str = "faulty", monitor: str = "m", kind: str = "window") -> DiagnosisRecord:
    return DiagnosisRecord(
        monitor=monitor,
        kind=kind,
        state=state,
        report={"i": i, "nan": float("nan")},
        created_s=1_000_000.0 + i,
        window=i,
        t_start_s=float(i),
        t_end_s=i + 0.5,
        top_fault="plate" if state == "faulty" else None,
        severity=0.1 * i,
        confidence=0.9,
        latency_s=0.4,
    )


def test_sqlite_is_in_wal_mode_with_full_sync(tmp_path: Path):
    import sqlalchemy as sa

    store = Store(sqlite_url(tmp_path / "s.db"))
    with store.engine.connect() as conn:
        assert conn.execute(sa.text("PRAGMA journal_mode")).scalar() == "wal"
        assert conn.execute(sa.text("PRAGMA synchronous")).scalar() == 2  # FULL


def test_one_transaction_per_diagnosis_with_points_and_state(tmp_path: Path):
    store = Store(sqlite_url(tmp_path / "s.db"))
    did = store.add_diagnosis(
        rec(1),
        {"anomaly": 2.0, "bad": float("nan")},
        1,
        10.0,
        {"window_seq": 1, "last": {"window": 1}},
    )
    row = store.get_diagnosis(did)
    assert row["report"] == {"i": 1, "nan": None}  # JSON has no NaN: stored as null
    assert store.health_points("m") == [("anomaly", 1, 10.0, 2.0)]  # NaN points are skipped
    assert store.load_state("m") == {"window_seq": 1, "last": {"window": 1, "diagnosis_id": did}}
    assert store.get_diagnosis(999) is None and store.load_state("other") is None


def test_paging_and_filters(tmp_path: Path):
    store = Store(sqlite_url(tmp_path / "s.db"))
    for i in range(1, 8):
        store.add_diagnosis(rec(i, "healthy" if i % 2 else "faulty"))
    store.add_diagnosis(rec(8, kind="upload"))
    page1 = store.list_diagnoses(limit=3)
    page2 = store.list_diagnoses(limit=3, before_id=page1[-1]["id"])
    assert [r["window"] for r in page1] == [8, 7, 6] and [r["window"] for r in page2] == [5, 4, 3]
    assert [r["window"] for r in store.list_diagnoses(state="faulty")] == [8, 6, 4, 2]
    span = store.list_diagnoses(since_s=1_000_003.0, until_s=1_000_005.0)
    assert [r["window"] for r in span] == [4, 3]
    assert store.count_diagnoses(kind="window") == 7


def test_a_missing_folder_and_a_bad_url_are_one_line_errors(tmp_path: Path):
    with pytest.raises(ConfigError, match="no folder"):
        Store(sqlite_url(tmp_path / "nope" / "s.db"))
    with pytest.raises(ConfigError, match="not a database URL"):
        Store("::::")
    with pytest.raises(ConfigError, match="no driver"):
        Store("nosuchdb://x/y")


def test_an_unwritable_database_is_a_store_error(tmp_path: Path):
    if os.geteuid() == 0:
        pytest.skip("root writes read-only files; the full-disk test covers write failures")
    path = tmp_path / "ro.db"
    Store(sqlite_url(path)).add_diagnosis(rec(1))
    path.chmod(0o444)
    with pytest.raises(StoreError, match="cannot store a diagnosis"):
        Store(sqlite_url(path)).add_diagnosis(rec(2))


def test_a_full_disk_is_a_store_error_and_nothing_half_written(small_fs):
    from .conftest import fill

    store = Store(sqlite_url(small_fs.path / "s.db"))
    store.add_diagnosis(rec(1))
    free = fill(small_fs)
    big = DiagnosisRecord(**{**rec(2).__dict__, "report": {"blob": "x" * 400_000}})
    with pytest.raises(StoreError, match="full"):
        store.add_diagnosis(big)
    free()
    assert [r["window"] for r in store.list_diagnoses()] == [1]
    store.add_diagnosis(rec(3))  # space again: it works again
    assert [r["window"] for r in store.list_diagnoses()] == [3, 1]


WRITER = r"""
import sys, time
from pumpfdi.service.store import DiagnosisRecord, Store
store = Store(sys.argv[1])
i = 0
while True:
    i += 1
    store.add_diagnosis(DiagnosisRecord(monitor="k", kind="window", state="faulty",
                        report={"i": i, "pad": "x" * 2000}, created_s=time.time(), window=i),
                        {"anomaly": float(i)}, i, float(i), {"window_seq": i})
    print(i, flush=True)
"""


@pytest.mark.slow
def test_kill_9_loses_no_committed_diagnosis(tmp_path: Path):
    url = sqlite_url(tmp_path / "k.db")
    proc = subprocess.Popen([sys.executable, "-c", WRITER, url], stdout=subprocess.PIPE, text=True)
    acked = 0
    assert proc.stdout is not None
    while acked < 200:  # let it commit a few hundred transactions, then kill it mid-stream
        acked = int(proc.stdout.readline())
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(10)
    proc.stdout.close()
    store = Store(url)
    import sqlalchemy as sa

    with store.engine.connect() as conn:
        assert conn.execute(sa.text("PRAGMA integrity_check")).scalar() == "ok"
    windows = [r["window"] for r in store.list_diagnoses(monitor="k", limit=100_000)]
    # every commit the writer reported is there (one more may have committed unreported),
    # with its point and its state, in one piece
    assert windows[-1] == 1 and len(windows) >= acked and windows == sorted(windows, reverse=True)
    assert len(windows) == len(set(windows)) == windows[0]
    assert len(store.health_points("k", 100_000)) == len(windows)
    assert store.load_state("k") == {"window_seq": windows[0]}


# ------------------------------------------------------------------------ PostgreSQL


def _pg_bin() -> Path | None:
    for cand in [shutil.which("initdb"), *sorted(Path("/usr/lib/postgresql").glob("*/bin/initdb"))]:
        if cand:
            return Path(cand).resolve().parent
    return None


@pytest.fixture(scope="module")
def postgres(tmp_path_factory: pytest.TempPathFactory):
    """A PostgreSQL server of this test module on a free loopback port (skipped without one).

    Debian's postgresql package (installed by .ci/run where apt is available); run as the
    ``postgres`` user when the tests run as root (the server refuses root)."""
    pytest.importorskip("psycopg", reason="psycopg (the dev extra) is not installed")
    bindir = _pg_bin()
    if bindir is None:
        pytest.skip("no PostgreSQL server binaries (Debian: apt-get install postgresql)")
    import tempfile

    root = Path(tempfile.mkdtemp(prefix="pumpfdi-pg-"))  # in /tmp: every parent traversable
    data, sock = root / "data", root / "sock"
    sock.mkdir()
    prefix: list[str] = []
    if os.geteuid() == 0:
        import pwd

        try:
            pw = pwd.getpwnam("postgres")
        except KeyError:
            pytest.skip("running as root and there is no 'postgres' user to run the server")
        runuser = shutil.which("runuser")
        if runuser is None:
            pytest.skip("running as root without runuser(1) to start the server")
        for p in (root, sock):
            os.chown(p, pw.pw_uid, pw.pw_gid)
        prefix = [runuser, "-u", "postgres", "--"]
    init = subprocess.run(
        [
            *prefix,
            str(bindir / "initdb"),
            "-D",
            str(data),
            "-A",
            "trust",
            "-U",
            "postgres",
            "--no-sync",
        ],
        capture_output=True,
        text=True,
    )
    if init.returncode != 0:
        shutil.rmtree(root, ignore_errors=True)
        pytest.skip(f"initdb failed: {init.stderr.strip()[-300:]}")
    port = free_port()
    start = subprocess.run(
        [
            *prefix,
            str(bindir / "pg_ctl"),
            "-D",
            str(data),
            "-l",
            str(root / "log"),
            "-w",
            "-t",
            "60",
            "-o",
            f"-p {port} -k {sock} -c listen_addresses=127.0.0.1 -c fsync=off",
            "start",
        ],
        capture_output=True,
        text=True,
    )
    if start.returncode != 0:
        shutil.rmtree(root, ignore_errors=True)
        pytest.skip(f"PostgreSQL did not start: {start.stderr.strip()[-300:]}")
    try:
        yield f"postgresql+psycopg://postgres@127.0.0.1:{port}/postgres"
    finally:
        subprocess.run(
            [*prefix, str(bindir / "pg_ctl"), "-D", str(data), "-m", "immediate", "stop"],
            capture_output=True,
        )
        shutil.rmtree(root, ignore_errors=True)


def test_postgresql_store_round_trip(postgres: str):
    store = Store(postgres)
    assert store.dialect == "postgresql" and store.ping()
    did = store.add_diagnosis(rec(1), {"anomaly": 3.0}, 1, 5.0, {"window_seq": 1})
    store.add_diagnosis(rec(2, monitor="other-instance"))
    assert store.get_diagnosis(did)["report"]["i"] == 1
    assert store.health_points("m") == [("anomaly", 1, 5.0, 3.0)]
    assert [r["monitor"] for r in store.list_diagnoses()] == ["other-instance", "m"]
    assert store.list_diagnoses(monitor="m")[0]["id"] == did
    store.close()


def test_two_service_instances_share_one_postgresql_server(postgres: str):
    from pumpfdi.service import Monitor

    from .conftest import FakeEngine, check_samples

    monitors = [
        Monitor(FakeEngine(), name=f"pump-{k}", store=Store(postgres)).start() for k in range(2)
    ]
    for k, mon in enumerate(monitors):
        t, cols = check_samples(10.0, 0.2 + 0.1 * k)
        mon.feed_arrays(t, cols)
        mon.flush()
    for mon in monitors:
        assert mon.wait_idle(20)
        mon.stop()
        mon.store.close()
    s = Store(postgres)
    rows = s.list_diagnoses()
    got = {r["monitor"]: r["severity"] for r in rows if r["monitor"].startswith("pump-")}
    assert got == pytest.approx({"pump-0": 0.2, "pump-1": 0.3})
    again = Monitor(FakeEngine(), name="pump-1", store=s).start()
    assert again.last is not None and again.last.severity == pytest.approx(0.3)
    again.stop()
    s.close()
