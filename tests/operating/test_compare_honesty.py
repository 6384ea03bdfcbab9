"""What a comparison must say about itself (outside review 2026-12-22): orders in the noise floor,
peaks at the edge of the compared speeds, measured speeds left out, an order given twice."""

from __future__ import annotations

from synth import constant_speed

from emacorr.operating import OperatingRecord, order_track, parse_orders
from emacorr.operating.compare import compare_orders


def _records(speeds, amp28, noise):
    out = []
    for rpm, a in zip(speeds, amp28):
        ts, _ = constant_speed(rpm, 1.0, {28: (a, a / 2, 0.0)}, {}, noise=noise, seed=int(rpm))
        out.append(OperatingRecord(ts, rpm, "option", f"{rpm:g}.csv"))
    return out


def test_noise_floor_edge_peaks_and_unused_speeds_are_said():
    speeds = [1000.0, 1500.0, 2000.0, 2500.0]
    amp = [0.5, 0.9, 1.4, 2.0]  # rising: the largest at the top speed compared
    meas = _records(speeds, amp, noise=0.01)
    pred = _records(speeds[:3], amp[:3], noise=0.0)  # the prediction stops at 2000 rpm
    orders = (28.0, 33.0)  # order 33 is not in the signal: only noise there
    floor = order_track(meas, tuple(k + 0.5 for k in orders))
    cmp = compare_orders(order_track(meas, orders), order_track(pred, orders), floor=floor)
    low = cmp.near_floor()
    assert not low[0].any()  # order 28: 0.5 m/s^2 and more, far above the floor
    assert low[1].all()  # order 33: noise
    assert cmp.unused_measured_rpm == (2500.0,)
    edge = cmp.peak_at_edge("measured")
    assert edge[0].all()  # 2000 rpm, the last compared speed
    lines = cmp.peak_lines()
    assert any("order 28" in ln and "at the edge of the compared speeds 1000-2000 rpm" in ln for ln in lines)
    assert any("order 33" in ln and "noise floor" in ln for ln in lines)


def test_an_order_given_twice_is_compared_once():
    assert parse_orders("28,28,56") == (28.0, 56.0)


def test_same_sensors_under_other_node_numbers_are_matched_by_name_with_a_warning():
    """A study on another FE element size numbers the housing's nodes differently: the measured
    file's sensors (acc_end 5:+X, acc_top 9:-Z) are the predicted ones under other numbers."""
    import warnings
    from dataclasses import replace

    import pytest

    from emacorr.dofs import Dofs
    from emacorr.errors import EmacorrWarning

    meas = order_track(_records([1500.0], [1.0], noise=0.0), (28.0,))
    pred = replace(meas, dofs=Dofs.from_labels(["105:+X", "109:+Z"]))  # other nodes; acc_top's sign turned
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        cmp = compare_orders(meas, pred)
    assert cmp.sensors == ("acc_end", "acc_top") and cmp.sign == (1, -1)
    assert any(issubclass(x.category, EmacorrWarning) and "matched 2 sensor(s) by name and direction" in str(x.message)
               for x in w)
    # another direction under the same name is not the same sensor
    other = replace(meas, dofs=Dofs.from_labels(["105:+Y", "109:+Y"]))
    with pytest.raises(Exception, match="no channel matches a predicted sensor"):
        compare_orders(meas, other)
