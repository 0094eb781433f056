"""The tracker's typed status: one encoder, one decoder, what a driver's status must carry (clause 9)."""

from __future__ import annotations

import pytest

from scara_cpa_ros.checks.tracker_check import Exchange, Status, TrackerObservation, tracker_clauses
from scara_cpa_ros.errors import StatusError
from scara_cpa_ros.status import Level, StatusReport, TrackerStatus


@pytest.mark.parametrize(
    "status",
    [
        TrackerStatus(Level.OK, "reading 3", 3, 0, 1200, instrument="simulated laser tracker"),
        TrackerStatus(Level.WARN, "beam break", 2, 1, 0, 4, "Leica AT960"),
        TrackerStatus(Level.OK, "ready", 0, 0),
    ],
)
def test_a_tracker_status_reads_back_as_it_was_published(status):
    assert TrackerStatus.from_report(status.report()) == status


@pytest.mark.parametrize(
    "values, named",
    [({"lost": "0"}, "readings is ''"), ({"readings": "2", "lost": "-1"}, "lost is '-1'"),
     ({"readings": "2", "lost": "0", "streamed": "many"}, "streamed is 'many'")],
)  # fmt: skip
def test_a_status_without_decimal_counts_is_not_a_tracker_s(values, named):
    with pytest.raises(StatusError, match=named):
        TrackerStatus.from_report(StatusReport(Level.OK, "ok", values))


def test_the_contract_s_status_clause_fails_a_driver_whose_counts_are_not_decimal():
    exchange = Exchange(sent_ns=1, replied_ns=2, success=True, message="measured stamp_ns=2")
    clause = {c.number: c for c in tracker_clauses(TrackerObservation(True, [exchange], [], [
        Status(3, Level.OK, "ok", {"readings": "one", "lost": "0"})
    ]))}[9]  # fmt: skip
    assert not clause.passed and "1 without readings and lost as decimal counts" in clause.seen
