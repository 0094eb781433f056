"""The base of the package's nodes, and the spin that every node's main() runs."""

from __future__ import annotations

import dataclasses
import os
import sys
import tempfile
import threading
import warnings
from collections.abc import Callable
from typing import Any, ClassVar, TypeVar

import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.exceptions import InvalidParameterValueException, NameValidationException, ParameterException
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import qos_policy_name_from_kind
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.graph import check_environment_domain
from scara_cpa_ros.nodes import stop_requests
from scara_cpa_ros.parameters import parameter_range

T = TypeVar("T")
P = TypeVar("P")


class LeanNode(Node):
    """A node whose publishers and subscriptions carry one event handler, a subscription's warning of a
    publisher of incompatible QoS (a driver's best-effort joint states would otherwise go unheard), not
    rclpy's default four: each wake-up of the executor walks every handler, and the defaults double its
    cost."""

    def create_publisher(self, *args: Any, **kwargs: Any) -> Publisher:
        kwargs.setdefault("event_callbacks", PublisherEventCallbacks(use_default_callbacks=False))
        return super().create_publisher(*args, **kwargs)

    def create_subscription(self, msg_type: Any, topic: str, *args: Any, **kwargs: Any) -> Subscription:
        def incompatible(event: Any) -> None:
            self.get_logger().warning(
                f"New publisher discovered on topic '{topic}', offering incompatible QoS. No messages will be "
                f"received from it. Last incompatible policy: {qos_policy_name_from_kind(event.last_policy_kind)}"
            )

        quiet = SubscriptionEventCallbacks(incompatible_qos=incompatible, use_default_callbacks=False)
        kwargs.setdefault("event_callbacks", quiet)
        return super().create_subscription(msg_type, topic, *args, **kwargs)


class ScaraCpaNode(LeanNode):
    """A node with its parameters declared from its typed parameter set, a flag to stop, and a close."""

    NODE_NAME: ClassVar[str]

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME)
        self.finished = False
        """Set by the node when its work is done: run() then returns."""

    def declare(self, defaults: P) -> P:
        """Declares every parameter of the set `defaults` (graph.parameters) with its value there as the
        default and, for a number, its range (a value outside it stops the node with one line, and `ros2
        param describe` shows it); a mapping field gives a parameter per key. Refuses a parameter given to
        the node that it does not declare. Returns the values given (or the defaults)."""
        values: dict[str, Any] = {}
        for field in dataclasses.fields(defaults):  # type: ignore[arg-type]
            default = getattr(defaults, field.name)
            if isinstance(default, dict):
                values[field.name] = {name: self._declared(name, value, None) for name, value in default.items()}
            else:
                values[field.name] = self._declared(field.name, default, parameter_range(field))
        # rclpy keeps the parameters given (-p, --params-file) to itself, and ignores any never declared.
        unknown = sorted(name for name in self._parameter_overrides if not self.has_parameter(name))
        if unknown:
            raise ScaraCpaError(f"parameter {', '.join(unknown)} is not one of this node's")
        return dataclasses.replace(defaults, **values)  # type: ignore[type-var]

    def _declared(self, name: str, default: Any, bounds: tuple[float, float] | None) -> Any:
        """The parameter's value, declared with its default and range (once: a second call reads it)."""
        if self.has_parameter(name):
            return self.get_parameter(name).value
        descriptor = ParameterDescriptor()
        if bounds is None:
            return self.declare_parameter(name, default, descriptor).value
        low, high = bounds
        if isinstance(default, int) and not isinstance(default, bool):
            descriptor.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=1)]
        else:
            descriptor.floating_point_range = [FloatingPointRange(from_value=low, to_value=high)]
        try:
            return self.declare_parameter(name, default, descriptor).value
        except InvalidParameterValueException:
            given = self._parameter_overrides[name].value
            raise ScaraCpaError(f"parameter {name} is {given!r}, outside its range {low:g} to {high:g}") from None

    def close(self) -> None:
        """Called once when the node stops, before it is destroyed; the ROS context may be gone."""


def start_problem(error: Exception) -> str | None:
    """What stops a node or a probe from starting, in one line: a bad parameter, an invalid ROS name, a
    malformed ROS command line; None for an exception that is no such problem (a bug: its traceback)."""
    if isinstance(error, ScaraCpaError | ParameterException):
        return str(error)
    if isinstance(error, NameValidationException):
        # rclpy's message spans three lines: what is wrong, the name, a caret under the first bad character.
        what, name, *_ = [*str(error).splitlines(), "", ""]
        return f"{what.rstrip(':')}: {name.strip()} (check the parameters that name topics: controller, topics)"
    return None


def init_ros(args: list[str] | None = None) -> None:
    """rclpy.init, after the environment's domain is checked (DDS would print its own errors first); a
    ScaraCpaError for a command line rcl cannot read (`--ros-args -p` without its rule). rclpy installs no
    signal handlers: Ctrl-C stays Python's KeyboardInterrupt, in the main thread (see run)."""
    check_environment_domain()
    # rcl logs its own ERROR line on stderr before it raises: held back, and shown only if init succeeds.
    with tempfile.TemporaryFile() as held:
        sys.stderr.flush()
        stderr_fd = os.dup(2)
        os.dup2(held.fileno(), 2)
        try:
            rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        except _rclpy.RCLError as error:
            reason = str(error).split(", at ")[0].removeprefix("failed to initialize rcl: ")
            raise ScaraCpaError(f"the ROS arguments cannot be read: {reason}") from None
        finally:
            os.dup2(stderr_fd, 2)
            os.close(stderr_fd)
        held.seek(0)
        sys.stderr.write(held.read().decode(errors="replace"))


def run(node_class: type[ScaraCpaNode], args: list[str] | None = None) -> int:
    """Spins a node until Ctrl-C, SIGTERM or its own `finished`; always closes it.

    Ctrl-C and SIGTERM are handled in this thread, not by rclpy's handlers: those shut the context down from a
    thread of their own, which raced the node's close (2 of 25 recorders stopped under load died of SIGSEGV
    while writing the bag's metadata). The first stops the spin at its next turn (a spin waits 0.1 s at most):
    raised inside rclpy, a KeyboardInterrupt comes out of pybind11 as a RuntimeError, its message lost; a
    second interrupts the callback under way.

    A node that cannot start (a bad parameter, an invalid name, a malformed ROS command line, an unusable
    file) says why in one line on stderr and exits with 2.
    """
    warnings.simplefilter("ignore", RuntimeWarning)  # numpy's: the node checks and names what they signal
    node: ScaraCpaNode | None = None
    executor: SingleThreadedExecutor | None = None
    if threading.current_thread() is threading.main_thread():
        stop_requests.handle(stop_requests.while_running)
    try:
        try:
            init_ros(args)
            executor = SingleThreadedExecutor()
            node = node_class()
        except Exception as error:
            problem = start_problem(error)
            if problem is None:
                raise
            sys.stderr.write(f"{node_class.NODE_NAME}: error: {problem}; see msg_docs/topics.md for its parameters\n")
            return 2
        executor.add_node(node)
        while not node.finished and not stop_requests.received:
            executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def in_this_process(make: Callable[[], Node], work: Callable[[Node, SingleThreadedExecutor], T]) -> T:
    """Runs `work(node, executor)` on a node made by `make` in this process (a command's probe), then
    ends the node and the ROS context whatever happens. A probe that cannot start raises a ScaraCpaError
    (start_problem); Ctrl-C reaches the command as KeyboardInterrupt, rclpy's handlers not installed."""
    init_ros()
    try:
        node = make()
    except Exception as error:
        rclpy.try_shutdown()
        problem = start_problem(error)
        if problem is None:
            raise
        raise ScaraCpaError(problem) from None
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        return work(node, executor)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
