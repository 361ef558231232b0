"""One sign convention for the contact angle, in the code and everywhere it is described
(issue 18 item 12: the FMU's description said "gauge side" while the code measures toward
the field side, and the README and ARCHITECTURE.md gave different flange angles)."""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from turnout_contact import ContactModel

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def angles():
    model = ContactModel()
    tread = model.solve(s_m=-1.0, y_mm=0.0, load_N=80e3, opposite_wheel=False).rail_total("stock").dominant
    flange = model.solve(s_m=9.0, y_mm=10.0, load_N=80e3, opposite_wheel=False).rail_total("switch").dominant
    return tread.contact_angle_rad, flange.contact_angle_rad


def test_tread_and_flange_angles_are_positive_as_described(angles):
    tread, flange = angles
    assert tread == pytest.approx(0.025, abs=0.01)          # a 1:40 tread on a 1:40 canted rail
    assert 1.0 < flange < 1.2                               # the flange root on the gauge face


def _documented_flange_angles(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"flange contact(?: on the gauge face)? about \+([0-9.]+) rad", text)]


@pytest.mark.parametrize("document", ["README.md", "docs/ARCHITECTURE.md", "fmu_src/fmu_support/doc/index.html"])
def test_documents_give_the_computed_flange_angle_and_the_field_side(document, angles):
    text = (REPO / document).read_text(encoding="utf-8")
    values = _documented_flange_angles(text)
    assert values, f"{document} gives no flange contact angle"
    assert all(abs(v - angles[1]) < 0.1 for v in values), (values, angles[1])
    assert "field side" in text and "toward the gauge side" not in text


def test_fmu_variable_descriptions_say_field_side(angles):
    sys.path.insert(0, str(REPO / "fmu_src"))
    from switch_panel_contact_fmu import VARIABLES
    for name in ("stock_contact_angle", "switch_contact_angle"):
        text = next(v.description for v in VARIABLES if v.name == name)
        assert "rises toward the field side" in text, text
        assert all(abs(v - angles[1]) < 0.1 for v in _documented_flange_angles(text)), text
