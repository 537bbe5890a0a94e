"""Plain NumPy O(N^2) versions of the SPH sums, written independently of the Warp kernels."""

import math

import numpy as np

SIGMA_M4 = {1: 2.0 / 3.0, 2: 10.0 / (7.0 * math.pi), 3: 1.0 / math.pi}


def m4(r, h, dim):
    """Cubic spline W, dW/dr, dW/dh (Monaghan 1992, eq. 2.6), piecewise."""
    q = r / h
    f = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    df = np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0))
    s = SIGMA_M4[dim] / h**dim
    return s * f, s / h * df, -s / h * (dim * f + q * df)


def pair_geometry(x):
    dx = x[:, None, :] - x[None, :, :]
    return dx, np.linalg.norm(dx, axis=2)


def _density_sums(x, v, m, h, dim):
    """rho, Omega, grad_i W_ij(h_i) (zero for i = j) and v_ij of every pair."""
    dx, r = pair_geometry(x)
    w, dwdr, dwdh = m4(r, h[:, None], dim)
    rho = (m[None, :] * w).sum(axis=1)
    omega = 1 + h / (dim * rho) * (m[None, :] * dwdh).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        grad = np.where(r[..., None] > 0, dx * (dwdr / r)[..., None], 0.0)
    return rho, omega, grad, v[:, None, :] - v[None, :, :]


def density(x, v, m, h, dim):
    """rho, Omega, div v, |curl v| of Price (2012), eqs. 10, 31 at given h (gather, own h)."""
    rho, omega, grad, dv = _density_sums(x, v, m, h, dim)
    div = -(m[None, :] * np.einsum("ijk,ijk->ij", dv, grad)).sum(axis=1) / (omega * rho)
    curl = np.linalg.norm((m[None, :, None] * np.cross(dv, grad)).sum(axis=1), axis=1) / (omega * rho)
    return rho, omega, div, curl


def averaged_density(x, m, h, dim):
    """rho_i = sum_j m_j (W(r_ij, h_i) + W(r_ij, h_j)) / 2 (Hernquist & Katz 1989, eq. 2.9)."""
    _, r = pair_geometry(x)
    w_i = m4(r, h[:, None], dim)[0]
    w_j = m4(r, h[None, :], dim)[0]
    return (m[None, :] * 0.5 * (w_i + w_j)).sum(axis=1)


def velocity_gradient(x, v, m, h, dim):
    """(dv^a/dx^b)_i = -1/(Omega_i rho_i) sum_j m_j v_ij^a d_b W_ij(h_i) (Price 2012, eq. 79)."""
    rho, omega, grad, dv = _density_sums(x, v, m, h, dim)
    return -np.einsum("j,ija,ijb->iab", m, dv, grad) / (omega * rho)[:, None, None]


def averaged_gas_forces(x, v, m, h, rho, p, c, alpha, beta, dim, eps=0.01):
    """a_i and du_i/dt with the pair's mean kernel (Hernquist & Katz 1989, eqs. 2.17, 2.23):
    -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) grad_i Wbar_ij and P_i/rho_i^2 sum_j m_j v_ij .
    grad_i Wbar_ij + 1/2 sum_j m_j Pi_ij v_ij . grad_i Wbar_ij, Pi_ij with h_ij, c_ij, rho_ij."""
    n = len(m)
    acc, du = np.zeros((n, 3)), np.zeros(n)
    A = p / rho**2
    for i in range(n):
        d = x[i] - x
        r = np.linalg.norm(d, axis=1)
        near = (r > 0) & (r < 2 * np.maximum(h[i], h))
        d, r, j = d[near], r[near], np.flatnonzero(near)
        dwbar = 0.5 * (m4(r, h[i], dim)[1] + m4(r, h[j], dim)[1])
        vr = np.einsum("ij,ij->i", v[i] - v[j], d)
        hij = 0.5 * (h[i] + h[j])
        mu = hij * vr / (r * r + eps * hij * hij)
        visc = np.where(vr < 0, (-alpha * 0.5 * (c[i] + c[j]) * mu + beta * mu * mu)
                        / (0.5 * (rho[i] + rho[j])), 0.0)
        acc[i] = -np.sum((m[j] * (A[i] + A[j] + visc) * dwbar / r)[:, None] * d, axis=0)
        du[i] = A[i] * np.sum(m[j] * dwbar * vr / r) + 0.5 * np.sum(m[j] * visc * dwbar * vr / r)
    return acc, du


def gas_forces(x, v, m, h, rho, omega, p, c, alpha, beta, dim, eps=0.01, div=None, curl=None,
               grad_v=None, eta_crit=None, u=None, alpha_u=0.0):
    """a_i, du_i/dt, v_sig,i of Springel & Hernquist (2002) with Monaghan (1992) viscosity;
    with div and curl given, the viscosity carries the Balsara (1995) factor (F_i + F_j)/2;
    with velocity gradients given, mu_ij is taken from the velocities reconstructed to the pair
    midpoint with the van Leer limiter (Frontiere et al. 2017, eqs. 34-38); with u and alpha_u,
    du/dt gains the artificial conductivity of Price (2008), eq. 28, signal speed |v_ij . r_ij|."""
    n = len(m)
    if div is None:
        balsara = np.ones(n)
    else:
        balsara = np.abs(div) / (np.abs(div) + curl + 1e-4 * c / h)
    acc = np.zeros((n, 3))
    du = np.zeros(n)
    vsig = 2 * c.copy()
    A = p / (omega * rho**2)
    for i in range(n):
        for j in range(n):
            d = x[i] - x[j]
            r = np.linalg.norm(d)
            if i == j or r >= 2 * max(h[i], h[j]):
                continue
            dwi = m4(r, h[i], dim)[1]
            dwj = m4(r, h[j], dim)[1]
            vr = np.dot(v[i] - v[j], d)
            vr_visc = vr
            if grad_v is not None:
                a, b = d @ grad_v[i] @ d, d @ grad_v[j] @ d
                phi = 4 * a * b / (a + b) ** 2 if a * b > 0 else 0.0  # Frontiere eq. 35, van Leer
                eta = min(r / h[i], r / h[j])
                if eta < eta_crit:
                    phi *= np.exp(-(((eta - eta_crit) / 0.2) ** 2))
                vr_visc = np.dot(v[i] - v[j] - 0.5 * phi * (grad_v[i] + grad_v[j]) @ d, d)
            visc = 0.0
            if vr < 0 and vr_visc < 0:
                hij = 0.5 * (h[i] + h[j])
                mu = hij * vr_visc / (r * r + eps * hij * hij)
                visc = (-alpha * 0.5 * (c[i] + c[j]) * mu + beta * mu * mu) / (0.5 * (rho[i] + rho[j]))
                visc *= 0.5 * (balsara[i] + balsara[j])
            if vr < 0:
                vsig[i] = max(vsig[i], c[i] + c[j] - 3 * vr / r)
            else:
                vsig[i] = max(vsig[i], c[i] + c[j])
            dwbar = 0.5 * (dwi + dwj)
            acc[i] -= m[j] * (A[i] * dwi + A[j] * dwj + visc * dwbar) * d / r
            du[i] += A[i] * m[j] * dwi * vr / r + 0.5 * m[j] * visc * dwbar * vr / r
            if alpha_u:
                du[i] += alpha_u * m[j] * abs(vr) / r * (u[i] - u[j]) / (0.5 * (rho[i] + rho[j])) * dwbar
    return acc, du, vsig


def wendland_c2(r, h, dim):
    """Wendland C2 (2-D/3-D) W and dW/dr with support 2h (Dehnen & Aly 2012, table 1)."""
    C = {2: 7.0 / np.pi, 3: 21.0 / (2.0 * np.pi)}[dim]
    H = 2.0 * h
    s = r / H
    a = np.maximum(1.0 - s, 0.0)
    return C / H**dim * a**4 * (1 + 4 * s), C / H ** (dim + 1) * (-20.0 * s * a**3)


def continuity(x, v, m, h, rho, kind, c0, rho0, g, delta, dim):
    """D rho_i/Dt with the delta-SPH term (Molteni & Colagrossi 2009; Fourtakas 2019), fluid i."""
    b = c0**2 * rho0 / 7.0
    out = np.zeros(len(m))
    for i in np.flatnonzero(kind == 0):
        d = x[i] - x
        r = np.linalg.norm(d, axis=1)
        near = (r > 0) & (r < 2 * h[i])
        dw = wendland_c2(r[near], h[i], dim)[1]
        grad = d[near] * (dw / r[near])[:, None]
        rate = np.sum(m[near] * np.einsum("ij,ij->i", v[i] - v[near], grad))
        fluid = kind[near] == 0
        xji = -d[near]
        rho_h = rho0 * ((1 + rho0 * (xji @ g) / b) ** (1 / 7) - 1)
        psi = 2 * (rho[near] - rho[i] - rho_h) * np.einsum("ij,ij->i", xji, grad) / (
            r[near] ** 2 + 0.01 * h[i] ** 2)
        out[i] = rate + delta * h[i] * c0 * np.sum((psi * m[near] / rho[near])[fluid])
    return out


def adami_walls(x, h, kind, rho, p, c0, rho0, g, dim):
    """Wall pressure, density and sound speed of Adami et al. (2012), eq. 27, floored at 0."""
    b = c0**2 * rho0 / 7.0
    pw, rw, cw = p.copy(), rho.copy(), np.zeros(len(p))
    for k in np.flatnonzero(kind == 1):
        d = x[k] - x
        r = np.linalg.norm(d, axis=1)
        f = (kind == 0) & (r < 2 * h[k])
        w = wendland_c2(r[f], h[k], dim)[0]
        value = 0.0
        if w.sum() > 0:
            value = max((np.sum(p[f] * w) + g @ np.sum(d[f] * (rho[f] * w)[:, None], axis=0)) / w.sum(), 0.0)
        pw[k] = value
        rw[k] = rho0 * (value / b + 1) ** (1 / 7)
        cw[k] = c0 * (rw[k] / rho0) ** 3
    return pw, rw, cw


def pressure_at(points, normals, x, h, kind, rho, p, g, dim):
    """A pressure probe: (sum_f p_f W + g . sum_f rho_f (x - x_f) W) / sum_f W over the fluid
    within the support on the side of the point's normal ((x_f - x) . n >= 0), NaN if none."""
    out = np.full(len(points), np.nan)
    for k, (point, normal) in enumerate(zip(points, normals)):
        d = point - x
        r = np.linalg.norm(d, axis=1)
        f = (kind == 0) & (r < 2 * h[0]) & (d @ normal <= 0)
        w = wendland_c2(r[f], h[0], dim)[0]
        if w.sum() > 0:
            out[k] = (np.sum(p[f] * w) + g @ np.sum(d[f] * (rho[f] * w)[:, None], axis=0)) / w.sum()
    return out


def water_forces(x, v, m, h, rho, p, c, alpha, dim, eps=0.01):
    """dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) grad_i W_ij over every j (fluid
    and walls) with Monaghan's Pi_ij without beta (Monaghan 1994, eq. 2.6; 1992, eq. 4.1); no
    gravity. Every particle i (the walls' rows are what they would feel)."""
    acc = np.zeros((len(m), 3))
    for i in range(len(m)):
        d = x[i] - x
        r = np.linalg.norm(d, axis=1)
        near = (r > 0) & (r < 2 * h[i])
        dw = wendland_c2(r[near], h[i], dim)[1]
        vr = np.einsum("ij,ij->i", v[i] - v[near], d[near])
        mu = h[i] * vr / (r[near] ** 2 + eps * h[i] ** 2)
        visc = np.where(vr < 0, -alpha * 0.5 * (c[i] + c[near]) * mu / (0.5 * (rho[i] + rho[near])),
                        0.0)
        s = p[i] / rho[i] ** 2 + p[near] / rho[near] ** 2 + visc
        acc[i] -= np.sum((m[near] * s * dw / r[near])[:, None] * d[near], axis=0)
    return acc


def tait_energies(m, rho, x, rho0, b, g):
    """(elastic, potential) energy of Tait water: sum m e(rho), de = P/rho^2 drho,
    e = B/rho0 (((rho/rho0)^6 - 1)/6 + rho0/rho - 1), and -sum m g . x."""
    s = rho / rho0
    e = b / rho0 * ((s**6 - 1.0) / 6.0 + 1.0 / s - 1.0)
    return float(m @ e), float(-(m @ (x @ g)))


def no_penetration(x, v, boxes, contact, dt=0.0):
    """v after the walls' no-penetration condition: for each box (lower, upper) in turn, where
    x lies within ``contact`` of its surface (outside: from its closest point; inside: from
    its nearest face, the distance negative) and v points towards it, v loses that component.
    ``dt`` (swept): where x would come within ``contact`` of it moving dt along the normal
    component of v."""
    v = v.copy()
    for lower, upper in boxes:
        closest = np.clip(x, lower, upper)
        r = x - closest
        d = np.linalg.norm(r, axis=1)
        n = np.zeros_like(x)
        out = d > 0
        n[out] = r[out] / d[out, None]
        faces = np.concatenate([x - lower, upper - x], axis=1)  # depth below each face
        k = np.argmin(faces, axis=1)
        inside = ~out
        n[inside, k[inside] % 3] = np.where(k[inside] < 3, -1.0, 1.0)
        d[inside] = -faces[inside, k[inside]]
        towards = np.einsum("ij,ij->i", v, n)
        hit = (d + dt * towards < contact) & (towards < 0)
        v[hit] -= n[hit] * towards[hit, None]
    return v
