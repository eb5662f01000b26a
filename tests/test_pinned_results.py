"""Order-0 results of the numpy path pinned bit for bit across refactors.

The numbers were first printed by the implementation before the split of
``glinterp/curves.py`` into ``splines``, ``geodesic``, ``piecewise`` and
``sampling``, and printed again when the Newton iteration of
``glinterp/_polar.py`` moved to per-matrix scales and stops (a deliberate change
of rounding: no number moved by more than 2.2e-16, one unit in the last place),
and again when its step 0 moved from Frobenius scaling to the estimated optimal
one (no number moved by more than 6.7e-16, 4 units in the last place, on a Bezier
curve that passes near the projection's singular set; elsewhere 2.2e-16).
The results themselves are checked against independent scipy and numpy-SVD
references in ``tests/test_methods.py`` and ``tests/test_fast_projection.py``;
this module only guards that restructuring the code leaves every float
unchanged (``repr`` round-trips float64 exactly).
"""

import numpy as np
import pytest

import glinterp
from _reference import random_rigid
from conftest import may_pass_near_the_singular_set

W = np.diag([1.0, 2.0, 3.0])


def build(method, case):
    """The interpolator and the pinned numbers of one case (upper 3x4 block, row-major)."""
    if case == "paper":
        return glinterp.paper_interpolator(method).sample(5)[2, :3, :].ravel()
    if case == "W":
        return glinterp.paper_interpolator(method, W=W, tension=0.3).sample(4)[1, :3, :].ravel()
    if case == "inverse":
        return glinterp.paper_interpolator(method, interpolate_inverse=True).sample(4)[2, :3, :].ravel()
    if case == "gl32":
        return glinterp.paper_interpolator(method).getGLInterpolation(3, dtype=np.float32)[1].astype(float)
    rng = np.random.default_rng(8)
    keys = random_rigid(rng, 9, spread=3.0)
    times = np.cumsum(rng.uniform(0.5, 1.5, 9))
    assert times.tolist() == RANDOM_TIMES      # the same keys as when the numbers were printed
    interp = glinterp.Interpolator(method, keys=keys, times=times)
    a, b = interp.domain
    return interp(np.array([b - 0.37 * (b - a), a + 0.11 * (b - a)]))[:, :3, :].ravel()


@pytest.mark.parametrize("case", ["paper", "W", "inverse", "gl32", "random"])
# The methods that existed before the refactor (min_acceleration came later and is
# checked against its own independent references in tests/test_min_acceleration.py).
@may_pass_near_the_singular_set
@pytest.mark.parametrize("method", ("natural", "cardinal", "bezier", "geodesic"))
def test_order0_results_are_bit_for_bit_the_pinned_ones(method, case):
    got = build(method, case).tolist()
    assert got == PINNED[(method, case)]


RANDOM_TIMES = [0.9037796818421797, 1.8925620803525578, 2.462419476933123, 3.6781024467944192,
                4.497036053923523, 5.278839676496964, 6.670205096879608, 7.771317430559719,
                8.92999078421484]

PINNED = {
    ('natural', 'paper'): [
        0.9999999999999999, 0.0, 0.0, 1.4249999999999998,
        0.0, -1.0, -1.5313421029312503e-16, 1.4250000000000003,
        0.0, 1.5313421029312503e-16, -1.0, 0.9000000000000001,
    ],
    ('natural', 'W'): [
        0.9999999999999999, 0.0, 0.0, 2.0,
        0.0, -0.4999999999999998, -0.8660254037844387, 1.0,
        0.0, 0.8660254037844387, -0.4999999999999998, 1.5,
    ],
    ('natural', 'inverse'): [
        1.0, 0.0, 0.0, 1.0,
        0.0, -0.5000000000000004, 0.8660254037844384, 2.0,
        0.0, -0.8660254037844384, -0.5000000000000004, 1.5,
    ],
    ('natural', 'gl32'): [
        1.0, 0.0, 0.0, 0.0,
        0.0, -1.0, 1.531342130313781e-16, 0.0,
        0.0, -1.531342130313781e-16, -1.0, 0.0,
        1.4249999523162842, 1.4249999523162842, 0.8999999761581421, 1.0,
    ],
    ('natural', 'random'): [
        -0.6158053073133951, 0.7680299818948627, -0.17582312247037368, -0.9901302947485418,
        -0.765888355381312, -0.5311307263262903, 0.36237436256365685, 1.2527208231453264,
        0.1849293123762819, 0.35781293780784984, 0.9152983398659431, -0.20287385200337837,
        0.750005706271625, 0.2940370350540532, 0.5924809385766114, -3.2851678892065443,
        -0.1796332101121016, -0.771539897669256, 0.6102934508327412, 3.33822030951084,
        0.6365715595161493, -0.564152823551505, -0.5258405093695635, 1.6081521980936797,
    ],
    ('cardinal', 'paper'): [
        1.0, 0.0, 0.0, 1.4375,
        0.0, -1.0, -1.6148698540002277e-16, 1.4375,
        0.0, 1.6148698540002277e-16, -1.0, 1.0,
    ],
    ('cardinal', 'W'): [
        1.0, 0.0, 0.0, 1.637037037037037,
        0.0, -0.842360687174952, -0.5389141607919972, 1.2851851851851852,
        0.0, 0.5389141607919972, -0.842360687174952, 1.1888888888888889,
    ],
    ('cardinal', 'inverse'): [
        1.0, 0.0, 0.0, 1.2962962962962963,
        0.0, -0.8660254037844388, 0.49999999999999956, 1.3815285255267387,
        0.0, -0.49999999999999956, -0.8660254037844388, 1.2433044215427063,
    ],
    ('cardinal', 'gl32'): [
        1.0, 0.0, 0.0, 0.0,
        0.0, -1.0, 1.6148699021270997e-16, 0.0,
        0.0, -1.6148699021270997e-16, -1.0, 0.0,
        1.4375, 1.4375, 1.0, 1.0,
    ],
    ('cardinal', 'random'): [
        -0.7914607944232025, 0.5332835354658264, -0.2986611486150515, -0.2752897818677079,
        -0.5087772546915476, -0.845594629496792, -0.16160268461481486, 0.6413833569891707,
        -0.3387263143003882, 0.024049810129226582, 0.9405775303680303, 0.6267493430331721,
        -0.48768100544154996, 0.7853438667955965, 0.3813164667543995, 3.008406535683634,
        0.7703762483268775, 0.1816389020435256, 0.611169162571401, -2.2935077498331027,
        0.41071604904766507, 0.5918127407812058, -0.6935921041244005, -0.8479261412843837,
    ],
    ('bezier', 'paper'): [
        1.0, 0.0, 0.0, 1.625,
        0.0, -1.0, -6.4324905987065395e-16, 1.625,
        0.0, 6.4324905987065395e-16, -1.0, 2.5,
    ],
    ('bezier', 'W'): [
        0.9999999999999999, 0.0, 0.0, 2.2962962962962967,
        0.0, 1.586444216266439e-16, -0.9999999999999999, 1.0370370370370372,
        0.0, 0.9999999999999999, 1.586444216266439e-16, 2.8333333333333344,
    ],
    ('bezier', 'inverse'): [
        1.0000000000000002, 0.0, 0.0, 1.0370370370370372,
        0.0, -1.1537776118301384e-15, 1.0000000000000002, 1.9106836025229588,
        0.0, -1.0000000000000002, -1.1537776118301384e-15, -0.3409544950348182,
    ],
    ('bezier', 'gl32'): [
        1.0, 0.0, 0.0, 0.0,
        0.0, -1.0, 6.432490491830917e-16, 0.0,
        0.0, -6.432490491830917e-16, -1.0, 0.0,
        1.625, 1.625, 2.5, 1.0,
    ],
    ('bezier', 'random'): [
        -0.9447603713483195, 0.13379502490546266, -0.2992101803754877, -0.3030942734634398,
        0.31353609145526146, 0.102892072350331, -0.9439853498875986, 0.018844182656358652,
        -0.0955141878714529, -0.9856531401857352, -0.139157921647515, -0.706343912053546,
        0.2200898419131279, 0.7293665305051455, 0.6477537538799301, -0.6483057685495743,
        0.5882732778328499, -0.6289390249945673, 0.5083013411615963, 1.2506592905838396,
        0.7781356000559599, 0.269184262202993, -0.5674899302258863, 1.2061897894883709,
    ],
    ('geodesic', 'paper'): [
        1.0, 0.0, 0.0, 1.5,
        0.0, -1.0, -1.6653345369377348e-16, 1.5,
        0.0, 1.6653345369377348e-16, -1.0, 1.5,
    ],
    ('geodesic', 'W'): [
        1.0, 0.0, 0.0, 2.0,
        0.0, -0.4999999999999998, -0.8660254037844387, 1.0,
        0.0, 0.8660254037844387, -0.4999999999999998, 1.5,
    ],
    ('geodesic', 'inverse'): [
        1.0, 0.0, 0.0, 1.0,
        0.0, -0.5000000000000004, 0.8660254037844384, 2.0,
        0.0, -0.8660254037844384, -0.5000000000000004, 1.5,
    ],
    ('geodesic', 'gl32'): [
        1.0, 0.0, 0.0, 0.0,
        0.0, -1.0, 1.6653345369377348e-16, 0.0,
        0.0, -1.6653345369377348e-16, -1.0, 0.0,
        1.5, 1.5, 1.5, 1.0,
    ],
    ('geodesic', 'random'): [
        -0.543465122056296, 0.8208265036004949, -0.1757541239781379, -0.7281632995006548,
        -0.7547349417813171, -0.3861500749431736, 0.5303426131056543, 0.5825382911150655,
        0.36745180468013433, 0.4208704914915855, 0.829365541018521, -0.5793097454162421,
        0.6689696090769811, 0.43928795612647453, 0.5995879866488449, -2.4265830091868894,
        -0.00863358551404425, -0.8020211776699465, 0.5972331971433633, 2.5842094964622104,
        0.743239613672847, -0.4047074525767178, -0.5327351635628166, 1.4150220756898833,
    ],
}
