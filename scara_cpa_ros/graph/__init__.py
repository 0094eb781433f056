"""The ROS graph as processes: each node's typed parameters, its process on an isolated domain."""

from scara_cpa_ros.graph.processes import (
    NODES,
    Graph,
    NodeProcess,
    check_domain_id,
    check_environment_domain,
    default_domain_id,
    end_process,
    graph_environment,
)

__all__ = [
    "NODES",
    "Graph",
    "NodeProcess",
    "check_domain_id",
    "check_environment_domain",
    "default_domain_id",
    "end_process",
    "graph_environment",
]
