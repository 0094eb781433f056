"""leica_tracker against emscon_sim through real TPI bytes on loopback: the tracker driver contract
(check-tracker), a server killed and started again, a second client refused, and a server that sends bytes
that are no packet."""

from __future__ import annotations

import socket
import struct
import threading
import time

import numpy as np
import pytest
from graph_helpers import JOINT_ERRORS_OFF, log_text, run_scara_cpa, wait_for_target_in_view

from scara_cpa_ros.emscon.packets import ErrorResponse, decode


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.timeout(180)
@pytest.mark.parametrize("units", [{"length_unit": "in", "angle_unit": "gon", "coordinates": "SCW"}, {}])
def test_check_tracker_passes_the_leica_driver_on_emscon_sim(units, domain, graph):
    port = _free_port()
    graph.start("scara_sim")
    graph.start("emscon_sim", {"port": port, "beam_break_probability": 0.2, "seed": 4})
    graph.start("leica_tracker", {"port": port, "measurement_time_s": 0.05, **units})
    wait_for_target_in_view(domain)
    run = run_scara_cpa("check-tracker", "--domain-id", domain, "--samples", 15, domain=domain, timeout=150)
    print(run.stdout)
    assert run.returncode == 0, run.stdout + run.stderr
    lines = run.stdout.splitlines()
    assert [line.split(".")[0] for line in lines[:9]] == [f"PASS {k}" for k in range(1, 10)]


@pytest.mark.timeout(120)
def test_a_second_client_is_refused_with_the_header_s_status(graph):
    port = _free_port()
    graph.start("emscon_sim", {"port": port})
    deadline = time.monotonic() + 60
    first = None
    while first is None:
        try:
            first = socket.create_connection(("127.0.0.1", port), timeout=1)
        except OSError:
            assert time.monotonic() < deadline
            time.sleep(0.2)
    with first, socket.create_connection(("127.0.0.1", port), timeout=5) as second:
        data = second.recv(64)
    assert decode(data) == ErrorResponse(64, 10011)  # ES_C_Unknown, ES_RS_MultiConnectionsNotAllowed


def _garbage_server(port: int, stop: threading.Event, payload: bytes, close: bool = False) -> None:
    """Accepts each connection, sends `payload`, and keeps it open until the driver closes it (or, with
    `close`, closes it at once)."""
    with socket.socket() as listener:
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        listener.bind(("127.0.0.1", port))
        listener.listen(4)
        listener.settimeout(0.2)
        while not stop.is_set():
            try:
                connection, _ = listener.accept()
            except TimeoutError:
                continue
            with connection:
                connection.sendall(payload)
                if close:
                    continue
                connection.settimeout(0.2)
                while not stop.is_set():
                    try:
                        if connection.recv(4096) == b"":
                            break
                    except TimeoutError:
                        continue
                    except OSError:
                        break


RANDOM = bytes(np.random.default_rng(5).integers(0, 256, 300, dtype=np.uint8))
UNREADABLE = "unreadable bytes from the tracker"


@pytest.mark.timeout(120)
@pytest.mark.parametrize(
    "payload, close, said",
    [(struct.pack("<ii", 4, 0), False, UNREADABLE), (struct.pack("<ii", 20, 8) + bytes(12), False, UNREADABLE),
     (struct.pack("<ii", 16, 77) + bytes(8), False, UNREADABLE), (RANDOM, False, UNREADABLE),
     (struct.pack("<ii", 204, 9) + bytes(100), True, "the tracker closed the connection"),
     (struct.pack("<ii", 2**30, 10) + bytes(64), False, "more than the 1048576 this driver takes")],
    ids=["short", "wrong size", "no type", "random bytes", "truncated", "oversized"],
)  # fmt: skip
def test_bytes_that_are_no_packet_give_one_error_and_a_reconnect_never_a_traceback(payload, close, said, graph,
                                                                                     tmp_path):  # fmt: skip
    port = _free_port()
    stop = threading.Event()
    server = threading.Thread(target=_garbage_server, args=(port, stop, payload, close), daemon=True)
    server.start()
    try:
        graph.start("leica_tracker", {"port": port})
        log = tmp_path / "logs" / "leica_tracker.log"
        deadline = time.monotonic() + 60
        while log_text(log).count(said) < 2:  # refused, connected again, refused
            assert time.monotonic() < deadline, log_text(log)
            time.sleep(0.2)
    finally:
        stop.set()
        server.join(5)
    assert "Traceback" not in log_text(log)


@pytest.mark.timeout(400)
def test_a_campaign_through_tpi_measures_every_stop_once_though_its_server_is_killed(tmp_path, domain):
    import os
    import signal

    from graph_helpers import node_pid, scara_cpa_process

    from scara_cpa_ros.bag.campaign import read_campaign

    args = ("campaign", "--tracker", "emscon", "--no-verify", "--bag-directory", tmp_path, "--name", "tpi",
            "--domain-id", domain, "--seed", 5, *JOINT_ERRORS_OFF)  # fmt: skip
    out, killed = [], False
    with scara_cpa_process(*args, domain=domain) as process:
        for line in process.stdout:
            out.append(line)
            if not killed and line.startswith("measured ") and int(line.split()[1]) >= 20:
                os.kill(node_pid(domain, "emscon_sim"), signal.SIGKILL)
                killed = True
        process.wait(60)
        err = process.stderr.read()
    text = "".join(out)
    assert process.returncode == 0, text + err
    assert killed and "node emscon_sim stopped (killed by signal 9): started it again" in text
    recorded = read_campaign(tmp_path / "tpi")
    assert len(recorded.points) == 56 and not recorded.set_aside  # every stop once
    # The same calibration within its noise as through tracker_sim (0.003-0.005 mm at 500 held-out poses).
    mean_mm = float(text.split("validation poses against the true robot: mean ", 1)[1].split(" mm", 1)[0])
    assert mean_mm < 0.01, text
    driver_log = log_text(tmp_path / "tpi.logs" / "leica_tracker.log")
    assert "[ERROR]" in driver_log and "; connecting again in 0.5 s" in driver_log  # one ERROR, then backoff
    assert "Traceback" not in driver_log
