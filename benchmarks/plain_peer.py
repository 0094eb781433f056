"""The plain peer of the load benchmark: a typed rclpy subscriber writing each message with rosbags' Writer.

Run by load_benchmark.py: python benchmarks/plain_peer.py BAG_DIRECTORY
"""

from __future__ import annotations

import sys
from pathlib import Path

import rclpy
from geometry_msgs.msg import PointStamped
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("plain_peer")
    typestore = get_typestore(Stores.ROS2_JAZZY)
    writer = Writer(Path(sys.argv[1]), version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    connection = writer.add_connection("/laser_tracker/point", "geometry_msgs/msg/PointStamped", typestore=typestore)
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

    def write(message: PointStamped) -> None:
        writer.write(connection, node.get_clock().now().nanoseconds, serialize_message(message))

    node.create_subscription(PointStamped, "/laser_tracker/point", write, qos)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        writer.close()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
