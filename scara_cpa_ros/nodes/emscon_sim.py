"""emscon_sim: an emScon TPI server on loopback, a simulated tracker measuring scara_sim's true target; its
logic is scara_cpa_ros.emscon.TpiServer."""

from __future__ import annotations

import socket

import numpy as np
from sensor_msgs.msg import PointCloud2

from scara_cpa_ros.emscon.framing import PacketReader
from scara_cpa_ros.emscon.packets import Command, CommandPacket, ErrorResponse, ResultStatus, decode, encode
from scara_cpa_ros.emscon.server import Measure, Send, Stream, TpiServer
from scara_cpa_ros.errors import ScaraCpaError, TpiError
from scara_cpa_ros.graph.parameters import EmsconSimParameters
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.qos import STREAMED
from scara_cpa_ros.sim.stream import ContinuousStream
from scara_cpa_ros.sim.target import TargetTrack
from scara_cpa_ros.stamps import NS_PER_S, stamp_ns
from scara_cpa_ros.topics import SIM_TRUE_TARGET, stream_points

POLL_S = 0.002
"""How often the sockets are looked at."""


class EmsconSim(ScaraCpaNode):
    """Serves one TPI client at a time on 127.0.0.1:port; a second is refused with
    ES_RS_MultiConnectionsNotAllowed."""

    NODE_NAME = "emscon_sim"

    def __init__(self) -> None:
        super().__init__()
        p = self.declare(EmsconSimParameters())
        self.p = p
        self.rng = np.random.default_rng(p.seed)
        self.target = TargetTrack()
        self.max_age_ns = int(p.max_target_age_s * NS_PER_S)
        self.listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self.listener.bind(("127.0.0.1", p.port))
        except OSError as error:
            self.listener.close()
            raise ScaraCpaError(f"parameter port {p.port}: cannot listen on 127.0.0.1 ({error.strerror})") from None
        self.listener.listen(2)
        self.listener.setblocking(False)
        self.client: socket.socket | None = None
        self.session: TpiServer | None = None
        self.reader = PacketReader()
        self.outgoing = bytearray()
        self.measures: list[Measure] = []
        self.stream: ContinuousStream | None = None
        self.packet_due_ns = 0
        self.create_subscription(PointCloud2, SIM_TRUE_TARGET, self._on_target, STREAMED)
        self.create_timer(POLL_S, self._poll)
        self.get_logger().info(f"emScon TPI server on 127.0.0.1:{p.port}")

    def _on_target(self, batch: PointCloud2) -> None:
        self.target.add(*stream_points(stamp_ns(batch.header.stamp), bytes(batch.data)))

    def _now(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    def _poll(self) -> None:
        self._accept()
        if self.client is None or self.session is None:
            return
        try:
            data = self.client.recv(65536)
        except BlockingIOError:
            data = None
        except OSError as error:
            self._drop(f"the connection failed ({error.strerror})")
            return
        if data == b"":
            self._drop("the client closed the connection")
            return
        if data:
            try:
                for raw in self.reader.feed(data):
                    command = decode(raw, from_client=True)
                    if isinstance(command, CommandPacket):
                        self._perform(self.session.command(self._now(), command))
            except TpiError as error:
                self._drop(f"unreadable bytes from the client: {error}")
                return
        self._measurements()
        self._streamed()
        self._flush()

    def _accept(self) -> None:
        try:
            connection, address = self.listener.accept()
        except BlockingIOError:
            return
        if self.client is not None:
            refusal = encode(ErrorResponse(Command.UNKNOWN, ResultStatus.MULTI_CONNECTIONS_NOT_ALLOWED))
            try:
                connection.sendall(refusal)
            finally:
                connection.close()
            self.get_logger().warning(f"a second client {address[0]}:{address[1]} refused: one at a time")
            return
        connection.setblocking(False)
        connection.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.client, self.reader, self.outgoing = connection, PacketReader(), bytearray()
        offset_ns = round(self.p.clock_offset_s * NS_PER_S)
        self.session = TpiServer(self.p.noise(), self.rng, self.p.beam_break_probability, offset_ns,
                                 self.p.reseat_radius_m)  # fmt: skip
        self.measures, self.stream = [], None
        self.get_logger().info(f"client {address[0]}:{address[1]} connected")

    def _drop(self, why: str) -> None:
        assert self.client is not None
        self.client.close()
        self.client = self.session = None
        self.get_logger().info(f"client gone: {why}")

    def _perform(self, actions: list[Send | Measure | Stream]) -> None:
        for action in actions:
            match action:
                case Send(packet=packet):
                    self.outgoing += encode(packet)
                case Measure():
                    self.measures.append(action)
                case Stream(on=on, separation_ns=separation_ns):
                    if on:
                        self.stream = ContinuousStream(NS_PER_S / separation_ns, self.p.beam_break_probability)
                        self.stream.switch(True, self._now(), self.rng)
                    elif self.stream is not None:
                        self.stream.switch(False, self._now(), self.rng)
                        self._streamed(at_once=True)  # what it took, before the stop's reply

    def _measurements(self) -> None:
        """Each measurement whose time is over, once the true target at its instant is known (or too late)."""
        assert self.session is not None
        now = self._now()
        for measure in list(self.measures):
            known = self.target.latest_ns >= measure.instant_ns
            if now < measure.done_ns or not (known or now - measure.done_ns > self.max_age_ns):
                continue
            self.measures.remove(measure)
            truth = self.target.at(np.array([measure.instant_ns]))[0] if known and self.target.latest_ns else None
            self._perform(self.session.measured(truth))

    def _streamed(self, at_once: bool = False) -> None:
        """The continuous mode: a packet at the rate set (ES_SP_TcpDataPacketRate), of the readings since."""
        assert self.session is not None
        now = self._now()
        if self.stream is None or (now < self.packet_due_ns and self.stream.on and not at_once):
            return  # switched off, what it took goes at once
        self.packet_due_ns = now + NS_PER_S // self.session.settings.packet_rate
        due = self.stream.due(now, self.target)
        if len(due.stamps_ns) or due.broke:
            truth = self.target.at(due.stamps_ns) if len(due.stamps_ns) else np.zeros((0, 3))
            self._perform(self.session.stream(due.stamps_ns, truth, due.broke))
        if not self.stream.active:
            self.stream = None

    def _flush(self) -> None:
        assert self.client is not None
        if not self.outgoing:
            return
        try:
            sent = self.client.send(self.outgoing)
        except BlockingIOError:
            return
        except OSError as error:
            self._drop(f"the connection failed ({error.strerror})")
            return
        del self.outgoing[:sent]

    def close(self) -> None:
        if self.client is not None:
            self.client.close()
        self.listener.close()


def main(args: list[str] | None = None) -> int:
    return run(EmsconSim, args)


if __name__ == "__main__":
    raise SystemExit(main())
