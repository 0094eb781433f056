"""A tracker driver that breaks the contract (msg_docs/tracker_driver.md) on purpose: its readings are in
millimetres in a frame of its own, its replies give no stamp, and it publishes no status."""

import rclpy
from geometry_msgs.msg import PointStamped
from std_srvs.srv import Trigger

from scara_cpa_ros.nodes.qos import TIED


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("broken_tracker")
    points = node.create_publisher(PointStamped, "/laser_tracker/point", TIED)

    def measure(_request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        reading = PointStamped()
        reading.header.stamp = node.get_clock().now().to_msg()
        reading.header.frame_id = "tracker"
        reading.point.x, reading.point.y, reading.point.z = -330.4, 1455.4, -415.3  # mm, not m
        points.publish(reading)
        response.success, response.message = True, "ok"
        return response

    node.create_service(Trigger, "/laser_tracker/measure", measure)
    try:
        rclpy.spin(node)
    except BaseException:  # Ctrl-C or SIGTERM from the test: end quietly
        pass


if __name__ == "__main__":
    main()
