"""The paper's Appendix A points reproduce its Table 2 (CPA) and its DH baselines' residuals."""

import filecmp
from pathlib import Path

import numpy as np
import pytest

from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.paper import appendix_a_points

TABLE2_MATRIX = np.array(
    [
        [-0.383553, 0.923472, 0.009258, -295.393],
        [-0.923519, -0.383539, -0.003396, 2044.593],
        [0.000415, -0.009853, 0.999951, -413.640],
    ]
)


def test_packaged_points_are_the_papers():
    shared = Path(__file__).resolve().parents[2] / "shared" / "paper" / "appendix_a_identification_points.csv"
    if not shared.exists():
        pytest.skip("no shared/paper beside this checkout")
    assert filecmp.cmp(shared, appendix_a_points(), shallow=False)


def test_cpa_reproduces_table_2(paper_points):
    result = identify(paper_points, "cpa")
    matrix = result.model.T_tracker_base.as_matrix()
    np.testing.assert_allclose(matrix[:3, :3], TABLE2_MATRIX[:, :3], atol=2e-6, rtol=0)
    np.testing.assert_allclose(matrix[:3, 3] * 1e3, TABLE2_MATRIX[:, 3], atol=0.002, rtol=0)
    p = result.model.parameters
    assert p["a1"] * 1e3 == pytest.approx(325.034, abs=0.002)
    assert p["a2"] * 1e3 == pytest.approx(274.199, abs=0.002)
    assert p["I2"] == pytest.approx(0.000105, abs=2e-6)
    assert p["J2"] == pytest.approx(0.000114, abs=2e-6)
    assert p["dtheta1"] == 0.0
    # METHOD.md: eq. 13 gives d2 = 0.022 mm on these points; dtheta2 about 0.00024 rad.
    assert p["d2"] * 1e3 == pytest.approx(0.022, abs=0.001)
    assert p["dtheta2"] == pytest.approx(0.00024, abs=0.00001)
    assert any("eq. 13" in note for note in result.notes)


def test_dh1_reproduces_table_4_and_its_residuals(paper_points):
    result = identify(paper_points, "dh1")
    p = result.model.parameters
    assert p["d2"] * 1e3 == pytest.approx(0.022, abs=0.001)
    assert p["I2"] == p["J2"] == p["dtheta2"] == 0.0
    per_sweep = result.residuals.per_sweep
    assert per_sweep[1].mean_m * 1e3 == pytest.approx(0.103, abs=0.0005)
    assert per_sweep[2].mean_m * 1e3 == pytest.approx(0.070, abs=0.001)
    assert result.residuals.overall.max_m * 1e3 == pytest.approx(0.142, abs=0.0005)


def test_dh2_reproduces_the_papers_mean_residuals(paper_points):
    result = identify(paper_points, "dh2")
    assert result.model.parameters["I2"] == 0.0
    assert result.residuals.per_sweep[1].mean_m * 1e3 == pytest.approx(0.041, abs=0.001)
    assert result.residuals.per_sweep[2].mean_m * 1e3 == pytest.approx(0.010, abs=0.001)
    # Table 5 (lsqnonlin): a1 = 325.033 mm, dalpha2 = J2 = 0.000231 rad, dtheta2 = 0.000214 rad.
    assert result.model.parameters["a1"] * 1e3 == pytest.approx(325.033, abs=0.002)
    assert result.model.parameters["J2"] == pytest.approx(0.000231, abs=0.0001)


def test_vector_is_never_worse_than_cpa_on_its_own_data(paper_points):
    vector = identify(paper_points, "vector")
    cpa = identify(paper_points, "cpa")
    assert vector.residuals.overall.rms_m <= cpa.residuals.overall.rms_m
    assert vector.condition_number < 100
    assert all(vector.std[name] > 0 for name in vector.model.parameters if name != "dtheta1")
    # dtheta1 is held at 0 (the gauge); its std is the structure the real arm leaves against joint 1's value,
    # counted as an unknown offset of its zero (test_lack_of_fit).
    assert vector.std["dtheta1"] == pytest.approx(vector.lack_of_fit[0].structure) and vector.std["base_tz"] == 0.0
