"""Flutter sensitivities by the implicit-function theorem against central differences of certified points.

The reference is independent of the derivative formula (it differentiates nothing but the
certified flutter speed), not of the model: Richardson-extrapolated central differences with
steps 5e-4 and 2.5e-4 of the value, each point certified to 1e-11. Measured agreement: 3e-11
to 1.2e-7; the test asks 1e-6.
"""
import numpy as np
import pytest

from wingaero.cases import parse_case, read_case_data
from wingaero.derivatives import _central_difference, _value, flutter_derivatives


def paper_wing(angle=-10.0, sweep=10.0):
    data = read_case_data("paper-wing")
    data["section"]["plies"][0]["angle"], data["geometry"]["sweep"] = angle, sweep
    return data


def richardson(data, key, configuration):
    limit = parse_case(data).max_speed
    d = [_central_difference(data, key, configuration, _value(data, key), 1e-11, limit, h) for h in (5e-4, 2.5e-4)]
    return {q: (4 * d[1][q] - d[0][q]) / 3 for q in ("flutter_speed", "flutter_frequency")}


CASES = [
    (paper_wing(), "tip store", "section.plies.0.angle"),
    (paper_wing(), "tip store", "configurations.2.stores.0.mass_ratio"),
    (paper_wing(), "tip store", "configurations.2.stores.0.cg_offset"),
    (paper_wing(), "tip store", "configurations.2.stores.0.radius_of_gyration"),
    (paper_wing(), "tip store", "geometry.sweep"),
    (paper_wing(), "tip store", "flow.density"),
    (paper_wing(20.0, 0.0), "wing and tip stores", "section.plies.0.angle"),
    (read_case_data("goland"), None, "section.elastic_axis"),
    (read_case_data("goland"), None, "geometry.chord"),
]


@pytest.mark.parametrize("data,configuration,key", CASES, ids=[f"{c}:{k}" for _, c, k in CASES])
def test_implicit_function_derivatives_match_central_differences(data, configuration, key):
    d = flutter_derivatives(data, [key], configuration, tolerance=1e-10)[key]
    assert d["method"] == "implicit function"
    ref = richardson(data, key, configuration)
    for q in ("flutter_speed", "flutter_frequency"):
        assert d[q] == pytest.approx(ref[q], rel=1e-6, abs=1e-9 * abs(ref["flutter_speed"]))


def test_a_store_station_moves_the_elements_and_falls_back_to_central_differences():
    data = paper_wing()
    d = flutter_derivatives(data, ["configurations.1.stores.0.position"], "wing store", tolerance=1e-10)
    assert d["configurations.1.stores.0.position"]["method"] == "central difference"
    assert np.isfinite(d["configurations.1.stores.0.position"]["flutter_speed"])


def test_no_flutter_no_derivative():
    data = read_case_data("goland")
    data["solution"]["max_speed"] = 100.0  # Goland's wing flutters at 137 m/s
    assert flutter_derivatives(data, ["geometry.chord"]) is None
