"""The reference against eq. 11-12 and the double-support fraction 4 asin(dh/h) / 2 pi."""

import math

import numpy as np
import pytest

from gaitlab import reference
from gaitlab.schema import StyleConfig

PAPER = StyleConfig(name="paper", clearance=0.12, double_support_ratio=0.2, period=0.84)


def test_amplitude_and_offset_of_the_paper_style():
    # Sec. IV-B: h - dh = 0.12 and dh/h = 0.2 give h = 0.15, dh = 0.03.
    assert PAPER.amplitude == pytest.approx(0.15)
    assert PAPER.offset == pytest.approx(0.03)


@pytest.mark.parametrize("t, phase_offset", [(0.0, 0.0), (0.1, 0.0), (0.21, 0.0), (0.5, math.pi), (1.37, 0.0)])
def test_heights_follow_eq_11_12(t, phase_offset):
    h, dh, period = 0.15, 0.03, 0.84
    left = max(0.0, h * math.sin(2 * math.pi * t / period + phase_offset) - dh)
    right = max(0.0, h * math.sin(2 * math.pi * t / period + phase_offset + math.pi) - dh)
    assert reference.reference_heights(t, PAPER, phase_offset) == pytest.approx([left, right])


def test_peak_is_the_clearance_at_a_quarter_period():
    assert reference.reference_heights(0.84 / 4, PAPER) == pytest.approx([0.12, 0.0])
    assert reference.reference_heights(3 * 0.84 / 4, PAPER) == pytest.approx([0.0, 0.12])


def test_phase_offset_pi_swaps_the_feet():
    t = np.linspace(0, 2, 101)
    swapped = reference.reference_heights(t, PAPER, math.pi)
    np.testing.assert_allclose(swapped, reference.reference_heights(t, PAPER)[:, ::-1], atol=1e-12)


@pytest.mark.parametrize("ratio", [0.0, 0.2, 0.3, 0.6])
def test_double_support_fraction_matches_a_sampled_curve(ratio):
    style = StyleConfig(name="x", clearance=0.12, double_support_ratio=ratio, period=0.84)
    t = (np.arange(200_000) + 0.5) / 200_000 * style.period
    heights = reference.reference_heights(t, style)
    both_down = np.mean((heights == 0).all(axis=1))
    assert both_down == pytest.approx(4 * math.asin(ratio) / (2 * math.pi), abs=1e-4)
    assert reference.double_support_fraction(style.double_support_ratio) == pytest.approx(4 * math.asin(ratio) / (2 * math.pi))


def test_vectorised_equals_scalar_loop():
    t = np.linspace(0, 3, 37)
    batch = reference.reference_heights(t, PAPER)
    assert batch.shape == (37, 2)
    np.testing.assert_array_equal(batch, np.array([reference.reference_heights(x, PAPER) for x in t]))


def test_reference_is_periodic():
    t = np.linspace(0, 1, 50)
    np.testing.assert_allclose(reference.reference_heights(t, PAPER), reference.reference_heights(t + 0.84, PAPER),
                               atol=1e-12)
