#!/usr/bin/python3
"""MAGYC's NLS method (Rodriguez-Martinez and Troni, IEEE JOE 2025; CoMPASLab/magyclib), written
again in NumPy/SciPy from its published residual for the speed comparison of issue 26 item 7.
Per sample the norm of

    e_i = C mdot_i + [omega_i - w]x (C m_i - b),   C = inv(S / det(S)^(1/3)),

S the symmetric soft iron (six parameters; the unit determinant inside the residual is MAGYC's
gauge of the scale that gyro rates cannot see), b the hard iron seen through C, w the gyro bias,
mdot the backward first difference of the readings (zero for the first). Solved as magyclib
solves it: SciPy's least_squares, trust-region reflective, 3-point numerical Jacobian, x_scale
'jac', ftol 1e-6, from S = I, b = w = 0. Returns the hard iron S b (C m - b = C (m - S b)).
"""
import numpy as np
import scipy.optimize


def unit_soft_iron(x):
    S = np.array([[x[0], x[1], x[2]], [x[1], x[3], x[4]], [x[2], x[4], x[5]]])
    return S * np.prod(np.linalg.eigvals(S)).real ** (-1.0 / 3.0)


def residuals(x, m, mdot, w):
    C = np.linalg.inv(unit_soft_iron(x))
    e = mdot @ C.T + np.cross(w - x[9:12], m @ C.T - x[6:9])
    return np.linalg.norm(e, axis=1)


def nls(m, w, t):
    """m: N x 3 readings, w: N x 3 rates (rad/s), t: N stamps (s). Returns the hard iron, the
    soft iron (unit determinant), the gyro bias and the number of residual evaluations."""
    mdot = np.vstack([np.zeros((1, 3)), np.diff(m, axis=0) / np.diff(t)[:, None]])
    x0 = np.array([1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    res = scipy.optimize.least_squares(residuals, x0, jac="3-point", method="trf", loss="linear", max_nfev=1000,
                                       ftol=1e-6, gtol=None, xtol=None, x_scale="jac", args=(m, mdot, w))
    S = unit_soft_iron(res.x)
    return S @ res.x[6:9], S, res.x[9:12], res.nfev
