"""The tracker's continuous mode under load: the recorder and the identification node, with a plain
peer beside them in the same run (a typed rclpy subscriber writing each message with rosbags' Writer).

Prints, for a soak at one rate: readings published and received by each, and the resident memory
of the recorder and identification node at start and end; then, in short steps of rising rate,
the highest rate each holds with zero loss, and the ratio of ours to the peer's.

Run: .venv/bin/python benchmarks/load_benchmark.py [--soak-seconds 600] [--soak-rate 1000]
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from scara_cpa_ros.config import config_file
from scara_cpa_ros.graph import Graph, end_process, graph_environment
from scara_cpa_ros.topics import PLAN, TRACKER_POINT

PEER = Path(__file__).with_name("plain_peer.py")


def _rss_mib(pid: int) -> tuple[float, float]:
    """Resident and peak resident memory of a process, MiB."""
    fields = dict(line.split(":", 1) for line in Path(f"/proc/{pid}/status").read_text().splitlines() if ":" in line)
    return int(fields["VmRSS"].split()[0]) / 1024, int(fields["VmHWM"].split()[0]) / 1024


def _cpu_s(pid: int) -> float:
    """User + system CPU time of a process so far, s (/proc/PID/stat fields 14 and 15)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _count(bag: Path, topic: str) -> int:
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return sum(t["message_count"] for t in info["topics_with_message_count"] if t["topic_metadata"]["name"] == topic)


def _publish_plan(domain: int) -> subprocess.Popen:
    """A latched plan, so that the identification node collects as in a campaign."""
    code = (
        "import rclpy,sys;from std_msgs.msg import String;from scara_cpa_ros.nodes.qos import LATCHED\n"
        "rclpy.init();n=rclpy.create_node('plan');p=n.create_publisher(String,sys.argv[1],LATCHED)\n"
        "p.publish(String(data=open(sys.argv[2]).read()))\n"
        "try:\n rclpy.spin(n)\nexcept BaseException:\n pass\n"
    )
    return subprocess.Popen([sys.executable, "-c", code, PLAN, str(config_file("paper_plan.yaml"))],
                            env=graph_environment(domain), stdin=subprocess.DEVNULL)  # fmt: skip


def run(rate: float, seconds: float, domain: int, work: Path, sample_s: float = 10.0) -> dict:
    graph = Graph(domain, work / "logs")
    peer = plan = None
    samples: list[tuple[float, float, float, float]] = []
    try:
        plan = _publish_plan(domain)
        recorder = graph.start("recorder", {"bag_directory": str(work), "bag_name": "ours", "topics": [TRACKER_POINT]})
        identification = graph.start("identification")
        peer = subprocess.Popen([sys.executable, str(PEER), str(work / "peer")], env=graph_environment(domain),
                                stdin=subprocess.DEVNULL)  # fmt: skip
        graph.start("scara_sim")
        time.sleep(3.0)  # every subscriber past its start-up before the stream's CPU is counted
        subscribers = {"recorder": recorder.pid, "identification": identification.pid, "peer": peer.pid}
        cpu_before = {name: _cpu_s(pid) for name, pid in subscribers.items()}
        tracker_log = work / "logs" / "tracker_sim.log"
        # A fixed number of readings: the count published is exact, not cut by a signal.
        stream = {"stream_rate_hz": float(rate), "stream_wait_for_subscribers": 3, "stream_count": int(rate * seconds)}
        tracker = graph.start("tracker_sim", {**stream, "beam_break_probability": 0.0})
        time.sleep(5.0)
        start = time.monotonic()
        while b"stream_count reached" not in tracker_log.read_bytes() and time.monotonic() - start < 3 * seconds:
            samples.append((*_rss_mib(recorder.pid), *_rss_mib(identification.pid)))
            time.sleep(min(sample_s, seconds))
        samples.append((*_rss_mib(recorder.pid), *_rss_mib(identification.pid)))
        time.sleep(2.0)
        cpu = {name: _cpu_s(pid) - cpu_before[name] for name, pid in subscribers.items()}
        graph.stop_node(tracker)
        time.sleep(2.0)
        graph.stop_node(identification)
        graph.stop_node(recorder)
        peer.send_signal(signal.SIGINT)
        peer.wait(30)
    finally:
        for process in (peer, plan):
            if process is not None:
                end_process(process)
        graph.stop()
    logs = {name: (work / "logs" / f"{name}.log").read_text() for name in ("tracker_sim", "identification")}

    def logged(name: str, pattern: str) -> int:
        found = re.search(pattern, logs[name])
        if found is None:
            raise SystemExit(f"load_benchmark: no count in the {name} log: {logs[name][-400:]}")
        return int(found.group(1))

    return {
        "published": logged("tracker_sim", r"streamed (\d+) readings"),
        "recorder": _count(work / "ours", TRACKER_POINT),
        "identification": logged("identification", r"received (\d+) readings"),
        "peer": _count(work / "peer", TRACKER_POINT),
        "rss": samples,
        "cpu_s": cpu,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--soak-seconds", type=float, default=600.0)
    parser.add_argument("--soak-rate", type=float, default=1000.0)
    parser.add_argument("--step-seconds", type=float, default=10.0)
    parser.add_argument("--rates", type=float, nargs="+", default=[1000.0, 2000.0, 3000.0, 4000.0, 6000.0, 8000.0])
    parser.add_argument("--domain-id", type=int, default=150 + os.getpid() % 50)
    args = parser.parse_args()
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.machine())  # fmt: skip
    print(f"machine: {cpu}, {os.cpu_count()} cores, Python {platform.python_version()}; ROS domain {args.domain_id}")
    with tempfile.TemporaryDirectory() as scratch:
        if args.soak_seconds > 0:
            r = run(args.soak_rate, args.soak_seconds, args.domain_id, Path(scratch) / "soak", sample_s=10.0)
            print(f"soak: {args.soak_rate:g} Hz for {args.soak_seconds:g} s, {r['published']} readings published")
            for name in ("recorder", "identification", "peer"):
                print(f"  {name:<15} received {r[name]:>8} ({r['published'] - r[name]} lost)")
            print("  " + _cpu_line(r))
            # At start, after a minute (the identification node's 30 s of unclaimed readings filled), at end.
            rss = r["rss"]
            minute = rss[min(6, len(rss) - 1)]
            print(f"  RSS MiB at start / 1 min / end: recorder {rss[0][0]:.1f} / {minute[0]:.1f} / {rss[-1][0]:.1f} "
                  f"(peak {rss[-1][1]:.1f}); identification {rss[0][2]:.1f} / {minute[2]:.1f} / {rss[-1][2]:.1f} "
                  f"(peak {rss[-1][3]:.1f})")  # fmt: skip
        held = {"recorder": 0.0, "identification": 0.0, "peer": 0.0}
        print(f"steps of {args.step_seconds:g} s:")
        for rate in args.rates:
            r = run(
                rate, args.step_seconds, args.domain_id, Path(scratch) / f"rate_{rate:g}", sample_s=args.step_seconds
            )
            lost = {name: r["published"] - r[name] for name in held}
            print(f"  {rate:>6g} Hz: published {r['published']:>7}, lost: "
                  + ", ".join(f"{name} {lost[name]}" for name in held))  # fmt: skip
            print("    " + _cpu_line(r))
            for name in held:
                # Held: no loss at this rate and at every lower one.
                if lost[name] == 0 and held[name] == _previous(args.rates, rate):
                    held[name] = rate

        def ratio(name: str) -> str:
            return f"{held[name] / held['peer']:.2f}" if held["peer"] else "n/a"

        print(f"highest rate held with zero loss: recorder {held['recorder']:g} Hz, identification "
              f"{held['identification']:g} Hz, plain peer {held['peer']:g} Hz; as a ratio to the peer: recorder "
              f"{ratio('recorder')}, identification {ratio('identification')}")  # fmt: skip


def _cpu_line(r: dict) -> str:
    """CPU time (user + system) per received message of each subscriber, and ours as a ratio to the peer's."""
    per = {name: r["cpu_s"][name] / max(r[name], 1) * 1e6 for name in ("recorder", "identification", "peer")}
    return "CPU per received message: " + ", ".join(
        f"{name} {us:.1f} us" + (f" ({us / per['peer']:.2f} of the peer's)" if name != "peer" else "")
        for name, us in per.items()
    )


def _previous(rates: list[float], rate: float) -> float:
    index = rates.index(rate)
    return rates[index - 1] if index else 0.0


if __name__ == "__main__":
    main()
