"""The nodes of a simulated campaign and the typed parameters each is started with (no ROS)."""

from __future__ import annotations

import socket
from pathlib import Path
from typing import Any

import numpy as np

from scara_cpa_ros.cli.campaign_options import CampaignOptions
from scara_cpa_ros.graph.parameters import (
    CompensatorParameters,
    EmsconSimParameters,
    IdentificationParameters,
    LeicaTrackerParameters,
    RecorderParameters,
    ScaraSimParameters,
    SequencerParameters,
    TrackerSimParameters,
    VerifierParameters,
)
from scara_cpa_ros.model.vector_model import VectorModel, is_joint_error_name, joint_code, joint_error_joint
from scara_cpa_ros.robot import RobotDescription, shipped_robot_file
from scara_cpa_ros.sequencing import DEFAULT_DWELL_S, FAST_POINT_S
from scara_cpa_ros.sim.campaign import defective, four_axis_truth, paper_T_tracker_base, paper_truth
from scara_cpa_ros.sim.joint_errors import ORDERS, JointErrors, seeded, simulated_values

CONTINUOUS_RATE_HZ = 1000.0
"""The simulated tracker's continuous rate, per simulated second at every time scale (a Leica AT960 streams
at 1 kHz): at time scale 12, 12 000 readings a wall second."""
_SHIPPED_TRUTHS = {"RR": paper_truth, "RRPR": four_axis_truth}
"""The shipped robots simulate the paper's measured arm (its Table 2), not just their nominal drawing."""


def simulated_truth(robot: RobotDescription, robot_path: Path, rng: np.random.Generator) -> VectorModel:
    """A robot like the description with random defects (the paper's measured arm for a shipped one)."""
    code = joint_code(robot.joint_types)
    shipped = code in _SHIPPED_TRUTHS and robot_path.resolve() == shipped_robot_file(robot.joint_types).resolve()
    nominal = _SHIPPED_TRUTHS[code]() if shipped else robot.nominal_model(paper_T_tracker_base())
    return defective(nominal, rng)


def with_joint_errors(truth: VectorModel, errors: JointErrors) -> VectorModel:
    """The truth with `errors` as the model's terms (each lost motion taken up, as a pose is reached)."""
    terms = {n: v for n, v in simulated_values(errors, truth.joint_types).items() if is_joint_error_name(n)}
    take_up = [joint_error_joint(n) or 0 for n in terms if n.startswith("take_up")]
    return truth.with_joint_errors(max(ORDERS), True, take_up).with_parameters(**terms)


def _tracker_nodes(options: CampaignOptions) -> list[tuple[str, Any]]:
    """tracker_sim; or emscon_sim, an emScon server on a free loopback port, and leica_tracker reading it."""
    measurement_s = FAST_POINT_S / options.time_scale
    if options.tracker == "sim":
        return [("tracker_sim", TrackerSimParameters(
            seed=options.seed, beam_break_probability=options.beam_breaks,
            continuous_rate_hz=CONTINUOUS_RATE_HZ * options.time_scale, clock_offset_s=options.tracker_clock_offset_s,
            measurement_time_s=measurement_s,
        ))]  # fmt: skip
    port = free_loopback_port()
    server = EmsconSimParameters(seed=options.seed, beam_break_probability=options.beam_breaks, port=port,
                                 clock_offset_s=options.tracker_clock_offset_s)  # fmt: skip
    rate_hz = min(CONTINUOUS_RATE_HZ * options.time_scale, 1000.0)  # whole ms apart (campaign_options refuses less)
    driver = LeicaTrackerParameters(port=port, measurement_time_s=max(0.001, measurement_s), continuous_rate_hz=rate_hz)
    return [("emscon_sim", server), ("leica_tracker", driver)]


def free_loopback_port() -> int:
    """A TCP port nothing listens on on 127.0.0.1 now (the system's choice)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def campaign_nodes(options: CampaignOptions, truth: VectorModel) -> list[tuple[str, Any]]:
    """Each node of the campaign with its parameters, in the order they are started: the recorder and the
    identification node first (they listen from the start), then the simulators, the sequencer and, for
    the pose test, the compensator and the verifier."""
    files, robot = options.files, str(options.robot_path)
    # The simulation runs time_scale times faster than real time: so do the dwell and the tracker.
    dwell_s = DEFAULT_DWELL_S / options.time_scale
    arm_errors = seeded(truth.joint_types, options.seed, options.robot.gear_ratios)
    simulated_robot = ScaraSimParameters(
        robot=robot,
        geometry={name: float(value) for name, value in truth.parameters.items() if not is_joint_error_name(name)},
        base_translation=truth.T_tracker_base.translation.tolist(),
        base_rotation_xyzw=truth.T_tracker_base.rotation.as_quat().tolist(),
        seed=options.seed,
        time_scale=options.time_scale,
        joint_errors=simulated_values(arm_errors, truth.joint_types) if options.sim_joint_errors else {},
    )
    nodes: list[tuple[str, Any]] = [
        ("recorder", RecorderParameters(bag_directory=str(files.bag.parent), bag_name=files.bag.name)),
        (
            "identification",
            IdentificationParameters(
                method=options.method, output=str(files.calibration), recover_from=str(files.bag), robot=robot,
                joint_errors=options.joint_errors,
            ),
        ),
        ("scara_sim", simulated_robot),
        *_tracker_nodes(options),
        (
            "sequencer",
            SequencerParameters(
                plan_file=str(options.plan_path), robot=robot, autostart=False,
                progress_file=str(files.logs / "progress.yaml"), dwell_s=dwell_s,
            ),
        ),
    ]  # fmt: skip
    test = options.pose_test
    if test is not None:
        verifier = VerifierParameters(robot=robot, cycles=test.cycles, output=str(files.verification),
                                      time_scale=options.time_scale, dwell_s=dwell_s)  # fmt: skip
        nodes += [("compensator", CompensatorParameters(robot=robot)), ("verifier", verifier)]
    return nodes
