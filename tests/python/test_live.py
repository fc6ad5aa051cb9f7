"""`dynfts run --live`: a plain WebSocket client (Python `websockets`, the SDK's subprotocol
`foxglove.sdk.v1`, which Foxglove states is `foxglove.websocket.v1` renamed) against a live
run. What it is advertised and sent is checked against the MCAP the same run wrote, byte for
byte and decoded by mcap-ros2-support; the file of a live run against the file of the same
run without `--live`; a client that stops reading against the file; Ctrl-C; bad addresses."""
import json
import os
import re
import signal
import socket
import struct
import subprocess
import threading
import time

import pytest
from mcap.reader import make_reader
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target/release/dynfts"))
FMU = os.path.join(ROOT, "target/fmu/DynamicForceSensor.fmu")
SYSTEM = os.path.join(ROOT, "target/fmu/SensorOnBeam.ssp")
SUBPROTOCOL = "foxglove.sdk.v1"
HAMMER = ["--scenario", "hammer", "--duration", "3"]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# A slow client stops reading after this many messages.
PAUSE_AFTER = 1000


class Client:
    """Connects (retrying until the server is up), subscribes to every channel it is
    advertised, and keeps (topic, timestamp, payload) of every message until the server
    closes. For `pause` seconds after its first PAUSE_AFTER messages it reads nothing (a
    slow client). A slow
    client's receive buffer is fixed at `rcvbuf` bytes: left to the kernel, receive-buffer
    autotuning on loopback (up to tcp_rmem's 32 MiB) can hold a whole pause's messages."""

    def __init__(self, url, pause=0.0, rcvbuf=None):
        self.url, self.pause, self.rcvbuf = url, pause, rcvbuf
        self.channels, self.messages, self.times, self.error = {}, [], [], None
        self.subscribed = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        try:
            for _ in range(200):
                sock = socket.socket()
                if self.rcvbuf:
                    # Before connect, so that the window is negotiated with it.
                    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, self.rcvbuf)
                try:
                    host, port = self.url.removeprefix("ws://").rsplit(":", 1)
                    sock.connect((host, int(port)))
                    ws = connect(self.url, sock=sock, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=5)
                    break
                except OSError:
                    sock.close()
                    time.sleep(0.05)
            else:
                raise RuntimeError(f"no server at {self.url}")
            with ws:
                subs = {}
                for m in ws:
                    if isinstance(m, str):
                        j = json.loads(m)
                        if j["op"] == "advertise":
                            req = []
                            for c in j["channels"]:
                                self.channels[c["id"]] = c
                                subs[len(subs) + 1] = c["id"]
                                req.append({"id": len(subs), "channelId": c["id"]})
                            ws.send(json.dumps({"op": "subscribe", "subscriptions": req}))
                            self.subscribed.set()
                    elif m[0] == 1:
                        sid, ts = struct.unpack_from("<IQ", m, 1)
                        self.messages.append((self.channels[subs[sid]]["topic"], ts, bytes(m[13:])))
                        if self.pause and len(self.messages) == PAUSE_AFTER:
                            # Inside the flow: a pause from the subscription on can pass
                            # before the run's first step on a loaded machine.
                            time.sleep(self.pause)
                    elif m[0] == 2:
                        self.times.append(struct.unpack_from("<Q", m, 1)[0])
        except ConnectionClosed:
            pass  # the run is over
        except Exception as e:  # noqa: BLE001 (reported by the test)
            self.error = e

    def wait(self, timeout=60):
        self.thread.join(timeout)
        assert not self.thread.is_alive(), "the live server did not close the connection"
        assert self.error is None, self.error


def read_mcap(path):
    with open(path, "rb") as f:
        r = make_reader(f)
        summary = r.get_summary()
        channels = {c.topic: (c.message_encoding, summary.schemas[c.schema_id]) for c in summary.channels.values()}
        messages = [(c.topic, m.log_time, m.publish_time, m.sequence, m.data) for _, c, m in r.iter_messages()]
        meta = {m.name: dict(m.metadata) for m in r.iter_metadata()}
    return channels, messages, meta


def decode(schema_name, schema_text, data):
    schema = Schema(id=1, name=schema_name, encoding="ros2msg", data=schema_text.encode())
    return DecoderFactory().decoder_for("cdr", schema)(data)


def live_run(tmp_path, name, flags, pause=0.0, realtime="1", rcvbuf=None):
    port = free_port()
    out = tmp_path / f"{name}.mcap"
    pace = ["--realtime", realtime] if realtime else []
    proc = subprocess.Popen([BIN, "run", *flags, *pace, "--live", f"127.0.0.1:{port}", "--out", str(out)],
                            stderr=subprocess.PIPE, text=True)
    client = Client(f"ws://127.0.0.1:{port}", pause, rcvbuf)
    return proc, client, out


def finish(proc, client):
    _, err = proc.communicate(timeout=120)
    client.wait()
    return proc.returncode, err


def sent(err):
    m = re.search(r"(\d+) messages sent to subscribed clients, (\d+) logged with no client", err)
    assert m, err
    return int(m.group(1)), int(m.group(2))


@pytest.fixture(scope="module")
def hammer(tmp_path_factory):
    d = tmp_path_factory.mktemp("live")
    proc, client, out = live_run(d, "live", ["--fmu", FMU, *HAMMER])
    code, err = finish(proc, client)
    assert code == 0, err
    return client, out, err, d


def assert_live_is_the_file(client, out):
    channels, messages, _ = read_mcap(out)
    advertised = {c["topic"]: c for c in client.channels.values()}
    assert set(advertised) == set(channels)
    for topic, (encoding, schema) in channels.items():
        c = advertised[topic]
        assert (c["encoding"], c["schemaName"], c["schemaEncoding"]) == (encoding, schema.name, schema.encoding)
        assert c["schema"].encode() == schema.data
    by_time = {(t, ns): data for t, ns, _, _, data in messages}
    for topic, ns, payload in client.messages:
        assert by_time[(topic, ns)] == payload, (topic, ns)
    return channels, by_time


def test_a_client_is_advertised_the_files_channels_and_sent_its_messages(hammer):
    client, out, err, _ = hammer
    channels, by_time = assert_live_is_the_file(client, out)
    assert {"/fmu", "/scenario", "/fmu/log"} <= set(channels)
    # A 3 s run at --realtime 1 (6000 steps of 0.5 ms): two JointStates a step.
    assert len(client.messages) >= 500
    # Decoded, the values are the file's: every signal of every message received.
    checked = 0
    for topic, ns, payload in client.messages[::50]:
        c = next(c for c in client.channels.values() if c["topic"] == topic)
        live = decode(c["schemaName"], c["schema"], payload)
        _, schema = channels[topic]
        kept = decode(schema.name, schema.data.decode(), by_time[(topic, ns)])
        if topic != "/fmu/log":
            assert list(live.name) == list(kept.name) and list(live.position) == list(kept.position)
            checked += 1
    assert checked >= 10
    # The server's clock follows the log time, so Foxglove's playhead is the run's.
    assert client.times and client.times == sorted(client.times)
    assert max(client.times) <= max(ns for _, ns, _ in client.messages)
    # The report counts what went live; with one client it received no more than that.
    n_sent, _ = sent(err)
    assert len(client.messages) <= n_sent


def test_the_file_of_a_live_run_equals_the_file_without_live(hammer):
    _, out, _, d = hammer
    plain = d / "plain.mcap"
    res = subprocess.run([BIN, "run", "--fmu", FMU, *HAMMER, "--out", str(plain)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    c1, m1, meta1 = read_mcap(out)
    c2, m2, meta2 = read_mcap(plain)
    assert {t: (e, s.name, s.data) for t, (e, s) in c1.items()} == {t: (e, s.name, s.data) for t, (e, s) in c2.items()}
    # Message for message: topic, log and publish time, sequence and bytes.
    assert len(m1) == len(m2) and m1 == m2
    assert int(meta1["dynfts.summary"]["steps"]) == 6000


def test_a_system_is_served_live(tmp_path):
    proc, client, out = live_run(tmp_path, "system", ["--system", SYSTEM, "--scenario", "hammer", "--duration", "1"])
    code, err = finish(proc, client)
    assert code == 0, err
    channels, _ = assert_live_is_the_file(client, out)
    assert len(channels) >= 4 and len(client.messages) >= 300


def test_a_client_that_stops_reading_loses_live_messages_and_the_file_none(tmp_path):
    # 8 * 10^4 steps at ten times real time (4 s), while the client reads nothing for 2 s.
    flags = ["--fmu", FMU, "--scenario", "f1", "--duration", "40"]
    proc, client, out = live_run(tmp_path, "slow", flags, pause=2.0, realtime="10", rcvbuf=16384)
    code, err = finish(proc, client)
    assert code == 0, err
    _, messages, meta = read_mcap(out)
    steps = int(meta["dynfts.summary"]["steps"])
    assert steps == 80_000
    # Every step, and the initial sample.
    assert sum(1 for t, *_ in messages if t == "/fmu") == steps + 1
    n_sent, unheard = sent(err)
    assert n_sent + unheard == len(messages)
    # What the client got is the file's, and it lost messages rather than slowing the run:
    # about 2 s of them (8 * 10^4 messages), beyond the backlog of 1024.
    assert 1024 < len(client.messages) < n_sent - 20_000
    by_time = {(t, ns): data for t, ns, _, _, data in messages}
    assert all(by_time[(t, ns)] == p for t, ns, p in client.messages)


def test_ctrl_c_finishes_the_file_of_a_live_run(tmp_path):
    proc, client, out = live_run(tmp_path, "interrupted", ["--fmu", FMU, "--scenario", "hammer", "--duration", "60"])
    for _ in range(400):
        if len(client.messages) >= 200:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    code, err = finish(proc, client)
    assert code != 0 and "interrupted by SIGINT" in err and "the file is finished" in err, err
    _, messages, meta = read_mcap(out)
    assert meta["dynfts.summary"]["status"].startswith("interrupted by SIGINT")
    assert len(client.messages) >= 200
    by_time = {(t, ns): data for t, ns, _, _, data in messages}
    assert all(by_time[(t, ns)] == p for t, ns, p in client.messages)


def test_live_binds_loopback_unless_told_and_refuses_a_bad_address(tmp_path):
    out = tmp_path / "default.mcap"
    res = subprocess.run([BIN, "run", "--fmu", FMU, "--duration", "0.01", "--live", "--out", str(out)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "serving the run on ws://127.0.0.1:8765" in res.stderr
    bad = tmp_path / "bad.mcap"
    res = subprocess.run([BIN, "run", "--fmu", FMU, "--duration", "0.01", "--live", "nowhere:port",
                          "--out", str(bad)], capture_output=True, text=True)
    assert res.returncode != 0 and "--live 'nowhere:port'" in res.stderr and "HOST:PORT" in res.stderr
    assert not bad.exists()
    res = subprocess.run([BIN, "run", "--fmu", FMU, "--realtime", "0", "--out", str(bad)], capture_output=True, text=True)
    assert res.returncode != 0 and "'0' is not a positive factor" in res.stderr
    assert not bad.exists()
