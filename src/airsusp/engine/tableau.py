"""The Runge-Kutta methods of the batch engine, as data.

Dormand-Prince 5(4) (explicit) for non-stiff runs and Radau IIA of order 5
(implicit, L-stable, stiffly accurate) for runs where the orifice makes the
pressure equalisation stiff.

Dormand-Prince 5(4)
-------------------

An explicit embedded pair with seven stages, the last evaluated at the new
point (first-same-as-last, so six right-hand-side evaluations per step). The
fifth-order solution advances the state (local extrapolation); the
difference to the embedded fourth-order solution estimates the local error
that the step-size controller keeps below the tolerance. A continuous
extension of order four interpolates inside every step (dense output); the
engine uses it for the output samples and to locate valve-switch instants.

Stage ``i`` evaluates ``K_i = f(t + C[i] h, y + h sum_j A[i, j] K_j)``; the
step is ``y_new = y + h sum_i B[i] K_i``, its error estimate
``h sum_i E[i] K_i`` with ``E = B - B_hat``, and the interpolant
``y(t + theta h) = y + h sum_i K_i sum_m P[i, m] theta^(m+1)``.

References
----------
[1] J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta
    formulae", J. Comput. Appl. Math. 6 (1980) 19-26.
    DOI 10.1016/0771-050X(80)90013-3 (coefficients A, B, B_hat, C).
[2] L. F. Shampine, "Some practical Runge-Kutta formulas", Math. Comp. 46
    (1986) 135-150. DOI 10.1090/S0025-5718-1986-0815836-3 (the fourth-order
    continuous extension P).
[3] E. Hairer, S. P. Norsett, G. Wanner, Solving Ordinary Differential
    Equations I, 2nd ed., Springer (1993), sections II.4-II.6 (step-size
    control, PI controller, dense output). DOI 10.1007/978-3-540-78862-1
"""

from __future__ import annotations

from fractions import Fraction as F

import numpy as np

__all__ = ["A", "B", "B_HAT", "C", "E", "ERROR_ORDER", "ORDER", "P", "RADAU_C", "RADAU_E",
           "RADAU_MU_COMPLEX", "RADAU_MU_REAL", "RADAU_P", "RADAU_T", "RADAU_TI", "STAGES"]

#: Order of the propagated solution and of the error estimate [-].
ORDER = 5
ERROR_ORDER = 4
#: Number of stages (the seventh is the first of the next step) [-].
STAGES = 7

_C = [F(0), F(1, 5), F(3, 10), F(4, 5), F(8, 9), F(1), F(1)]
_A = [
    [],
    [F(1, 5)],
    [F(3, 40), F(9, 40)],
    [F(44, 45), F(-56, 15), F(32, 9)],
    [F(19372, 6561), F(-25360, 2187), F(64448, 6561), F(-212, 729)],
    [F(9017, 3168), F(-355, 33), F(46732, 5247), F(49, 176), F(-5103, 18656)],
    [F(35, 384), F(0), F(500, 1113), F(125, 192), F(-2187, 6784), F(11, 84)],
]
_B = [F(35, 384), F(0), F(500, 1113), F(125, 192), F(-2187, 6784), F(11, 84), F(0)]
_B_HAT = [F(5179, 57600), F(0), F(7571, 16695), F(393, 640), F(-92097, 339200),
          F(187, 2100), F(1, 40)]
_P = [
    [F(1), F(-8048581381, 2820520608), F(8663915743, 2820520608),
     F(-12715105075, 11282082432)],
    [F(0), F(0), F(0), F(0)],
    [F(0), F(131558114200, 32700410799), F(-68118460800, 10900136933),
     F(87487479700, 32700410799)],
    [F(0), F(-1754552775, 470086768), F(14199869525, 1410260304),
     F(-10690763975, 1880347072)],
    [F(0), F(127303824393, 49829197408), F(-318862633887, 49829197408),
     F(701980252875, 199316789632)],
    [F(0), F(-282668133, 205662961), F(2019193451, 616988883),
     F(-1453857185, 822651844)],
    [F(0), F(40617522, 29380423), F(-110615467, 29380423), F(69997945, 29380423)],
]

#: Nodes c_i [-].
C = np.array([float(c) for c in _C])
#: Coupling coefficients a_ij [-] (lower triangular, row i for stage i).
A = np.array([[float(a) for a in row] + [0.0] * (STAGES - len(row)) for row in _A])
#: Weights of the fifth-order solution b_i [-].
B = np.array([float(b) for b in _B])
#: Weights of the embedded fourth-order solution b^_i [-].
B_HAT = np.array([float(b) for b in _B_HAT])
#: Error weights e_i = b_i - b^_i [-] (exact rational differences).
E = np.array([float(b - bh) for b, bh in zip(_B, _B_HAT, strict=True)])
#: Dense-output coefficients: b_i(theta) = sum_m P[i, m] theta^(m+1) [-].
P = np.array([[float(v) for v in row] for row in _P])

# Radau IIA of order 5 ----------------------------------------------------------
#
# The three-stage collocation method at the Radau points c = ((4 - sqrt 6)/10,
# (4 + sqrt 6)/10, 1): fully implicit, L-stable and stiffly accurate (the
# last stage is the new point), of order 5 (stage order 3). The stage
# increments Z_i = Y_i - y solve Z = h (A x I) F(Z) by a simplified Newton
# iteration, decoupled by the eigenvalues of A^-1 (one real, MU_REAL, and a
# complex pair, MU_COMPLEX) into one real and one complex linear system of
# the state's size: W = TI Z, Z = T W. The error estimate is the embedded
# formula ``(MU_REAL/h I - J)^-1 (f(t, y) + sum_i E_i Z_i / h)``, and the
# collocation polynomial ``y + sum_k Q_k theta^(k+1)``, ``Q = Z^T P``, is
# the dense output.
#
# References
# [4] E. Hairer, G. Wanner, Solving Ordinary Differential Equations II, 2nd
#     ed., Springer (1996), section IV.8 (implementation of RADAU5: eqs.
#     (8.15)-(8.20), transformation of the Newton system, error estimate,
#     step-size prediction (8.25)). DOI 10.1007/978-3-642-05221-7

_S6 = 6.0 ** 0.5
#: Nodes c_i [-].
RADAU_C = np.array([(4.0 - _S6) / 10.0, (4.0 + _S6) / 10.0, 1.0])
#: Weights of the embedded error estimate E_i [-].
RADAU_E = np.array([-13.0 - 7.0 * _S6, -13.0 + 7.0 * _S6, -1.0]) / 3.0
#: Real eigenvalue of A^-1 [-].
RADAU_MU_REAL = 3.0 + 3.0 ** (2.0 / 3.0) - 3.0 ** (1.0 / 3.0)
#: Complex eigenvalue of A^-1 (the other one is its conjugate) [-].
RADAU_MU_COMPLEX = complex(3.0 + 0.5 * (3.0 ** (1.0 / 3.0) - 3.0 ** (2.0 / 3.0)),
                           -0.5 * (3.0 ** (5.0 / 6.0) + 3.0 ** (7.0 / 6.0)))
#: Eigenvectors of A^-1 (real form): Z = T W [-].
RADAU_T = np.array([
    [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
    [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
    [1.0, 1.0, 0.0]])
#: Inverse of RADAU_T: W = TI Z [-].
RADAU_TI = np.array([
    [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
    [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
    [0.50287263494578682, -2.57192694985560522, 0.59603920482822492]])
#: Collocation polynomial coefficients: Q = Z^T P [-].
RADAU_P = np.array([
    [13.0 / 3.0 + 7.0 * _S6 / 3.0, -23.0 / 3.0 - 22.0 * _S6 / 3.0, 10.0 / 3.0 + 5.0 * _S6],
    [13.0 / 3.0 - 7.0 * _S6 / 3.0, -23.0 / 3.0 + 22.0 * _S6 / 3.0, 10.0 / 3.0 - 5.0 * _S6],
    [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0]])
