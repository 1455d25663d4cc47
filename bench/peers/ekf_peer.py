#!/usr/bin/env python3
"""The same EKF + RTS smoother as `vmm filter`, in Python with numpy, for a speed comparison.

Model: the MAVMM (or any model whose coefficient names spell monomials of u, v, r, delta,
thrust) in the prime system of method.md sec. 2-4, as src/system.c. The Jacobian is computed
by complex-step differentiation (exact to rounding, so the filter is the same as the C one
with its analytic Jacobian). Filter: method sec. 7 with vmm's defaults -- forward Euler
predict, Joseph-form update with the heading innovation wrapped, R, Q, P0 from
(q_u, q_v, q_r, e_pos, e_psi), initial state from a least-squares line through the first
n_init samples evaluated at t[0], P0 its covariance plus Q (or --p0 method) -- and the RTS backward pass with a linear solve for the
gain. Accelerations by np.gradient(edge_order=2) (the same second-order formulas as vmm_diff_span with span 0).

Usage: ekf_peer.py SHIP PARAMS RUN.csv [--n-init N] [--compare C_OUT.csv] [--repeat K]
Prints `name value unit` lines: peer_numpy_filter_run_us_per_sample, and with --compare the
largest differences from the C output.
"""
import argparse
import math
import re
import time

import numpy as np


def read_pairs(path):
    out = {}
    with open(path) as f:
        for line in f:
            line = line.split('#', 1)[0].split()
            if len(line) >= 2:
                out[line[0]] = line[1]
    return out


FACTORS = ('thrust', 'delta', 'u', 'v', 'r')


def monomial(suffix):
    """Exponents (u, v, r, delta, thrust) of a coefficient-name suffix such as 'vvdelta'."""
    e = {'u': 0, 'v': 0, 'r': 0, 'delta': 0, 'thrust': 0}
    s = suffix
    while s:
        for fac in FACTORS:
            if s.startswith(fac):
                e[fac] += 1
                s = s[len(fac):]
                break
        else:
            if s == '0':
                break
            raise ValueError('cannot parse monomial %r' % suffix)
    return (e['u'], e['v'], e['r'], e['delta'], e['thrust'])


class Model:
    def __init__(self, ship_path, params_path):
        ship = {k: float(v) for k, v in read_pairs(ship_path).items()}
        p = read_pairs(params_path)
        self.kind = p.pop('model')
        p = {k: float(v) for k, v in p.items()}
        self.L, rho = ship['L'], ship['rho']
        half_rho = 0.5 * rho
        L = self.L
        m = ship['m'] / (half_rho * L ** 3)
        Iz = ship['I_z'] / (half_rho * L ** 5)
        xG = ship['x_G'] / L
        self.m, self.xG = m, xG
        self.Mu = m - p.get('Xudot', 0.0)
        Mvv = m - p.get('Yvdot', 0.0)
        Mvr = m * xG - p.get('Yrdot', 0.0)
        Mrv = m * xG - p.get('Nvdot', 0.0)
        Mrr = Iz - p.get('Nrdot', 0.0)
        S = Mvv * Mrr - Mvr * Mrv
        self.Minv = np.array([[Mrr / S, -Mvr / S], [-Mrv / S, Mvv / S]])
        self.half_rho_L2 = half_rho * L * L
        self.linear = self.kind == 'lvmm'
        xr = ship['x_r'] / L
        terms = {'X': [], 'Y': [], 'N': []}
        for name, val in p.items():
            if name[0] in 'XYN' and not name.endswith('dot'):
                terms[name[0]].append((monomial(name[1:]), val))
        # ties for Y delta terms the file does not give
        have_y = {e for e, _ in terms['Y']}
        for e, val in terms['N']:
            if e[3] > 0 and e not in have_y:
                terms['Y'].append((e, val / xr))
        self.E = {}
        self.C = {}
        for d in 'XYN':
            self.E[d] = np.array([e for e, _ in terms[d]], dtype=float).reshape(-1, 5)
            self.C[d] = np.array([c for _, c in terms[d]], dtype=float)

    def f(self, x, delta, T):
        """x: (6, k) real or complex; returns xdot (6, k)."""
        psi, u, v, r = x[2], x[3], x[4], x[5]
        V2 = u * u + v * v
        V = np.sqrt(V2)
        up, vp, rp = u / V, v / V, r * self.L / V
        Tp = T / (self.half_rho_L2 * V2)
        base = np.stack([up, vp, rp, np.full_like(up, delta), Tp])  # (5, k)
        F = []
        for d in 'XYN':
            E = self.E[d]
            mono = np.prod(base[None, :, :] ** E[:, :, None], axis=1)  # (nterms, k)
            F.append(self.C[d] @ mono)
        m, xG = self.m, self.xG
        FX, FY, FN = F
        if self.linear:
            FY = FY - m * rp
            FN = FN - m * xG * rp
        else:
            FX = FX + m * rp * vp + m * xG * rp * rp
            FY = FY - m * up * rp
            FN = FN - m * xG * up * rp
        a0 = FX / self.Mu
        a1 = self.Minv[0, 0] * FY + self.Minv[0, 1] * FN
        a2 = self.Minv[1, 0] * FY + self.Minv[1, 1] * FN
        kv = V2 / self.L
        kr = V2 / (self.L * self.L)
        c, s = np.cos(psi), np.sin(psi)
        return np.stack([u * c - v * s, u * s + v * c, r, a0 * kv, a1 * kv, a2 * kr])

    def f_jac(self, x, delta, T, h=1e-30):
        X = np.empty((6, 7), dtype=complex)
        X[:, :] = x[:, None]
        X[:, 1:] += 1j * h * np.eye(6)
        Fx = self.f(X, delta, T)
        return Fx[:, 0].real, Fx[:, 1:].imag / h


def wrap(a):
    return a - 2 * math.pi * math.ceil((a - math.pi) / (2 * math.pi))


def initial_state(t, z, n_init):
    ok = np.all(np.isfinite(z), axis=1)
    idx = np.nonzero(ok)[0][:max(n_init, 2)]
    ts, zs = t[idx], z[idx].copy()
    zs[:, 2] = zs[0, 2] + np.array([wrap(p - zs[0, 2]) for p in zs[:, 2]])
    tm = ts.mean()
    dt = ts - tm
    stt = np.sum(dt * dt)
    mean = zs.mean(axis=0)
    slope = (dt @ (zs - mean)) / stt
    d = t[0] - tm
    x = np.empty(6)
    x[:3] = mean + slope * d
    c, s = math.cos(x[2]), math.sin(x[2])
    x[3] = slope[0] * c + slope[1] * s
    x[4] = -slope[0] * s + slope[1] * c
    x[5] = slope[2]
    return x, (len(idx), d, stt, c, s)


def initial_cov(R, info):
    """The covariance of the initial estimate (vmm's default P0 mode 'data')."""
    m, d, stt, c, s = info
    sx2, sy2, sp2 = R[0, 0], R[1, 1], R[2, 2]
    ai, a_s, ac = 1.0 / m + d * d / stt, 1.0 / stt, d / stt
    P = np.zeros((6, 6))
    P[0, 0], P[1, 1], P[2, 2] = sx2 * ai, sy2 * ai, sp2 * ai
    P[3, 3] = a_s * (sx2 * c * c + sy2 * s * s)
    P[4, 4] = a_s * (sx2 * s * s + sy2 * c * c)
    P[5, 5] = sp2 * a_s
    P[3, 4] = P[4, 3] = a_s * (sy2 - sx2) * c * s
    P[0, 3] = P[3, 0] = sx2 * ac * c
    P[0, 4] = P[4, 0] = -sx2 * ac * s
    P[1, 3] = P[3, 1] = sy2 * ac * s
    P[1, 4] = P[4, 1] = sy2 * ac * c
    P[2, 5] = P[5, 2] = sp2 * ac
    return P


def run_filter(model, t, z, delta, thrust, n_init=5, q=(0.003, 0.003, 0.0019), e_pos=0.05, e_psi=0.5,
               p0='data'):
    n = len(t)
    h = float(np.median(np.diff(t)))
    sp, sy = e_pos / 3, e_psi / 3 * math.pi / 180
    R = np.diag([sp * sp, sp * sp, sy * sy])
    Q = np.diag([q[0] * h, q[1] * h, q[2] * math.pi / 180 * h])
    x, info = initial_state(t, z, n_init)
    if p0 == 'method':
        P = np.diag([sp * sp, sp * sp, sy * sy, Q[0, 0], Q[1, 1], Q[2, 2]])
    else:
        P = initial_cov(R, info)
        P[3:, 3:] += Q
    xf = np.empty((n, 6)); Pf = np.empty((n, 6, 6))
    xp = np.empty((n, 6)); Pp = np.empty((n, 6, 6)); A = np.empty((n, 6, 6))
    I6 = np.eye(6)
    for k in range(n):
        if k:
            dt = t[k] - t[k - 1]
            fx, J = model.f_jac(x, delta[k - 1], thrust[k - 1])
            Ak = I6 + dt * J
            x = x + dt * fx
            P = Ak @ P @ Ak.T
            P[3:, 3:] += dt * dt * Q
            A[k] = Ak
        xp[k] = x; Pp[k] = P
        rows = np.nonzero(np.isfinite(z[k]))[0]
        if len(rows):
            nu = z[k, rows] - x[rows]
            for j, i in enumerate(rows):
                if i == 2:
                    nu[j] = wrap(nu[j])
            S = P[np.ix_(rows, rows)] + R[np.ix_(rows, rows)]
            K = np.linalg.solve(S, P[rows, :]).T
            x = x + K @ nu
            IKC = I6.copy()
            IKC[:, rows] -= K
            P = IKC @ P @ IKC.T + K @ R[np.ix_(rows, rows)] @ K.T
            P = 0.5 * (P + P.T)
        xf[k] = x; Pf[k] = P
    xs = xf.copy(); Ps = Pf.copy()
    for k in range(n - 2, -1, -1):
        G = np.linalg.solve(Pp[k + 1], A[k + 1] @ Pf[k]).T
        d = xs[k + 1] - xp[k + 1]
        d[2] = wrap(d[2])
        xs[k] = xf[k] + G @ d
        Pk = Pf[k] + G @ (Ps[k + 1] - Pp[k + 1]) @ G.T
        Ps[k] = 0.5 * (Pk + Pk.T)
    acc = np.stack([np.gradient(xs[:, 3 + j], t, edge_order=2) for j in range(3)], axis=1)
    return xs, Ps, acc


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('ship'); ap.add_argument('params'); ap.add_argument('run')
    ap.add_argument('--n-init', type=int, default=5)
    ap.add_argument('--p0', choices=('data', 'method'), default='data')
    ap.add_argument('--compare')
    ap.add_argument('--repeat', type=int, default=3)
    a = ap.parse_args()
    model = Model(a.ship, a.params)
    d = np.genfromtxt(a.run, delimiter=',', names=True)
    t = d['time']; z = np.stack([d['x0'], d['y0'], d['psi']], axis=1)
    delta = d['delta']; thrust = d['thrust'] if 'thrust' in d.dtype.names else np.zeros_like(t)
    best = float('inf')
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        xs, Ps, acc = run_filter(model, t, z, delta, thrust, n_init=a.n_init, p0=a.p0)
        best = min(best, time.perf_counter() - t0)
    print('peer_numpy_filter_run_us_per_sample %.3f us' % (best / len(t) * 1e6))
    if a.compare:
        c = np.genfromtxt(a.compare, delimiter=',', names=True)
        names = ['x0', 'y0', 'psi', 'u', 'v', 'r']
        dx = max(np.max(np.abs(c[nm] - xs[:, i])) for i, nm in enumerate(names))
        dacc = max(np.max(np.abs(c[nm] - acc[:, i])) for i, nm in enumerate(['u_dot', 'v_dot', 'r_dot']))
        dP = max(np.max(np.abs(c['P_' + nm] - Ps[:, i, i])) for i, nm in enumerate(names))
        print('peer_max_abs_diff_state %.3g -' % dx)
        print('peer_max_abs_diff_acc %.3g -' % dacc)
        print('peer_max_abs_diff_Pdiag %.3g -' % dP)


if __name__ == '__main__':
    main()
