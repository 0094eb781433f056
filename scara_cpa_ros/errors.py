"""Exception types of scara_cpa_ros: each names what is wrong and what to do."""


class ScaraCpaError(Exception):
    """Base of every error this package raises on bad input or unusable data."""


class PointsFileError(ScaraCpaError):
    """A points or joints CSV file cannot be read as documented."""


class CalibrationFileError(ScaraCpaError):
    """A calibration YAML file is missing, malformed or of another format."""


class SweepError(ScaraCpaError):
    """A sweep cannot serve for identification (too few points, too small, mislabelled...).

    `rows` names the points at fault when the problem is theirs (not the sweep's as a whole).
    """

    def __init__(self, message: str, rows: tuple[int, ...] = ()) -> None:
        super().__init__(message)
        self.rows = rows


class IdentifiabilityError(ScaraCpaError):
    """The data cannot identify the model's parameters (rank-deficient Jacobian)."""


class ModelError(ScaraCpaError):
    """A robot model is inconsistent (unknown joint type, missing parameter...)."""


class PlanFileError(ScaraCpaError):
    """A campaign plan file is missing or malformed."""


class RobotFileError(ScaraCpaError):
    """A robot description file is missing or malformed, or a plan does not fit its robot."""


class TrajectoryError(ScaraCpaError):
    """A joint trajectory that is refused: unknown joints, non-finite values, beyond the limits, or one
    that cannot be corrected."""


class UrdfError(ScaraCpaError):
    """A URDF or xacro file that cannot take the calibration: unreadable, or its joints do not fit."""


class BagError(ScaraCpaError):
    """A bag cannot be read, written or recovered as asked."""


class NothingRecordedError(BagError):
    """A bag to recover holds not one complete record: there is nothing in it to keep."""


class NoCampaignYetError(BagError):
    """A bag (being recorded) that holds no campaign's data yet: no file, no plan, or nothing to identify."""


class ProgressFileError(ScaraCpaError):
    """A sequencer progress file is unreadable, of another plan, or cannot be written."""


class OutputError(ScaraCpaError):
    """An output path that must not be written: not a regular file, an input, existing without --force."""


class ReportError(ScaraCpaError):
    """A report that cannot be made from what a bag holds."""


class StatusError(ScaraCpaError):
    """A status (diagnostic_msgs/DiagnosticStatus) that is not what its node documents."""


class VerificationFileError(ScaraCpaError):
    """A verification document (a pose test's figures) that is missing a field or has one of the wrong type."""


class StreamError(ScaraCpaError):
    """A batch of /laser_tracker/stream that is not the documented PointCloud2 (x, y, z, t: float64)."""


class SweepEventError(ScaraCpaError):
    """A continuous sweep's start or end (/sequencer/sweep) that is not what the sequencer documents."""


class RegistryError(ScaraCpaError):
    """The calibration registry cannot be opened, read or written as asked (or refuses what it was given)."""


class TpiError(ScaraCpaError):
    """Bytes on an emScon TPI connection that are no packet of the header's."""
