"""One set of error metrics for both codes of the peer benchmark (benchmarks/peers.py).

Readers (I/O only) bring each code's output to the same per-particle arrays
(x, v: (N, 3); rho, p, m, u, h; t, steps, dim):
  * PySPH: RUN/plain_initial.npz and plain_final.npz, written from PySPH's own output files
    by ``peers_pysph.py plain`` (ghosts dropped), and RUN/front.npz for the dam breaks;
  * warpsph: the first and last RUN/snapshots/snapshot_*.h5 (fluid /PartType0, walls
    /PartType1 or /Boundary) and the per-step probe series /Restart/Probes.
For the dam break onto a box (obstacle), every output's fluid (x, p, h): PySPH's
RUN/plain_series.npz (``peers_pysph.py plain --series``), warpsph's every snapshot.
The metric functions see only those arrays and the front series (t, x_max of the fluid
particle centres), so every error below is the same code for both. Exact references come
from warpsph.exact (Riemann solver, Sedov-Taylor solution, Martin & Moyce data).
"""
from __future__ import annotations

import glob
import json
import os

import numpy as np

G = 9.81


# ------------------------------------------------------------------------------ readers --
def _state(X, V, rho, p, m, u, h, t, steps, dim):
    f = lambda a: np.asarray(a, dtype=np.float64)
    return dict(x=f(X), v=f(V), rho=f(rho), p=f(p), m=f(m), u=f(u), h=f(h), t=float(t),
                steps=int(steps), dim=int(dim))


def read_pysph(run, which, array='fluid'):
    d = np.load(os.path.join(run, 'plain_%s.npz' % which))
    n = len(d[array + '_x'])
    get = lambda k: d['%s_%s' % (array, k)] if '%s_%s' % (array, k) in d else np.zeros(n)
    X = np.stack([get('x'), get('y'), get('z')], 1)
    V = np.stack([get('u'), get('v'), get('w')], 1)
    dim = 1 if not X[:, 1:].any() else (2 if not X[:, 2].any() else 3)
    return _state(X, V, get('rho'), get('p'), get('m'), get('e'), get('h'), d['t'],
                  d['count'], dim)


def _snapshots(run):
    files = sorted(glob.glob(os.path.join(run, 'snapshots', 'snapshot_*.h5')))
    if not files:
        raise FileNotFoundError('no warpsph snapshots in %s' % run)
    return files


def read_snapshot(path, kind='fluid'):
    """A warpsph snapshot: fluid under /PartType0, walls under /PartType1 or /Boundary."""
    import h5py
    with h5py.File(path, 'r') as f:
        if kind == 'fluid':
            g = f['PartType0']
        else:
            name = next((k for k in ('PartType1', 'Boundary') if k in f), None)
            if name is None:
                raise KeyError('%s: no /PartType1 or /Boundary group' % path)
            g = f[name]
        hd = f['Header'].attrs
        col = lambda k: g[k][()] if k in g else np.zeros(len(g['Coordinates']))
        # walls keep their density as WallDensity (yt would read a Density as gas)
        density = g['Density' if 'Density' in g or kind == 'fluid' else 'WallDensity'][()]
        return _state(g['Coordinates'][()], g['Velocities'][()], density,
                      col('Pressure'), g['Masses'][()], col('InternalEnergy'),
                      col('SmoothingLength'), hd['Time'], hd['Step'], hd['Dimension'])


def read_warpsph(run, which, kind='fluid'):
    files = _snapshots(run)
    return read_snapshot(files[0] if which == 'initial' else files[-1], kind)


def read(code, run, which, kind='fluid'):
    if code == 'pysph':
        return read_pysph(run, which, {'fluid': 'fluid', 'wall': 'boundary'}[kind])
    return read_warpsph(run, which, kind)


def front_series(code, run, dx):
    """(t, x_max of the fluid particle centres) at every step."""
    if code == 'pysph':
        d = np.load(os.path.join(run, 'front.npz'))
        return np.asarray(d['t'], float), np.asarray(d['x_max'], float)
    import h5py
    with h5py.File(_snapshots(run)[-1], 'r') as f:
        rows = f['Restart/Probes'][()]
        cols = json.loads(f['Restart'].attrs.get('ProbeColumns', '["t", "front_x"]'))
    t, front = rows[:, cols.index('t')], rows[:, cols.index('front_x')]
    return t.astype(float), front.astype(float) - 0.5 * dx  # front_x = x_max + dx/2


# ------------------------------------------------------------------------------ metrics --
def _binned(r, q, edges):
    idx = np.digitize(r, edges) - 1
    nb = len(edges) - 1
    ok = (idx >= 0) & (idx < nb)
    s = np.bincount(idx[ok], q[ok], minlength=nb)
    c = np.bincount(idx[ok], minlength=nb)
    with np.errstate(invalid='ignore', divide='ignore'):
        return s / c


def _l1(q, qe, vol, sel):
    return float(np.sum(np.abs(q - qe)[sel] * vol[sel]) / np.sum(vol[sel]))


def sod(fin, left=(1.0, 0.0, 1.0), right=(0.125, 0.0, 0.1), gamma=1.4, x_min=-0.5,
        x_max=0.5):
    """L1 of rho, u, p over the particles in [x_min, x_max], weighted by volume m/rho;
    p*, u*: medians over ((u* - 0.2) t, (u* - 0.05) t), inside the star plateau."""
    from warpsph.exact.riemann import GasState, RiemannSolution
    sol = RiemannSolution(GasState(*left), GasState(*right), gamma)
    x, t = fin['x'][:, 0], fin['t']
    s = (x >= x_min) & (x <= x_max)
    re, ue, pe = sol.sample(x, t)
    vol = fin['m'] / fin['rho']
    out = dict(N_tube=int(s.sum()), N=int(len(x)), t=t, steps=fin['steps'])
    for name, q, qe in (('rho', fin['rho'], re), ('u', fin['v'][:, 0], ue), ('p', fin['p'], pe)):
        out['L1_' + name] = _l1(q, qe, vol, s)
    us, ps = sol.star.u, sol.star.p
    plat = s & (x > (us - 0.2) * t) & (x < (us - 0.05) * t)
    out['p_star_rel'] = float(np.median(fin['p'][plat]) / ps - 1)
    out['u_star_rel'] = float(np.median(fin['v'][plat, 0]) / us - 1)
    return out


def sedov(fin, ini, gamma=5.0 / 3.0):
    """Shock radius: midpoint of the peak of the radial density profile (bins of dx,
    parabolic peak) and its outer half-maximum, against the similarity solution for the
    run's own initial energy; L1 of rho over r < 0.5 weighted by volume."""
    from warpsph.exact.sedov import SedovSolution
    d = fin['dim']
    E0 = float(np.sum(ini['m'] * (ini['u'] + 0.5 * (ini['v'] ** 2).sum(1))))
    E1 = float(np.sum(fin['m'] * (fin['u'] + 0.5 * (fin['v'] ** 2).sum(1))))
    rho0 = float(np.median(ini['rho']))
    dx = float((np.median(ini['m']) / rho0) ** (1.0 / d))
    sol = SedovSolution(d, gamma, energy=E0, rho0=rho0)
    t = fin['t']
    R = sol.shock_radius(t)
    r = np.sqrt((fin['x'][:, :d] ** 2).sum(1))
    edges = np.arange(0.0, 0.5 + 1e-12, dx)
    prof = _binned(r, fin['rho'], edges)
    rc = 0.5 * (edges[1:] + edges[:-1])
    k = int(np.nanargmax(prof))
    y0, y1, y2 = prof[k - 1:k + 2]
    den = y0 - 2 * y1 + y2
    r_peak = rc[k] + (0.5 * (y0 - y2) / den if den != 0 else 0.0) * dx
    half = 0.5 * (prof[k] + rho0)
    r_half = None
    for j in range(k, len(prof) - 1):
        if prof[j] >= half > prof[j + 1]:
            r_half = rc[j] + (prof[j] - half) / (prof[j] - prof[j + 1]) * dx
            break
    r_mid = 0.5 * (r_peak + r_half) if r_half is not None else None
    rho_e, _, _ = sol.profiles(r, t)
    vol = fin['m'] / fin['rho']
    return dict(N=int(len(r)), t=t, steps=fin['steps'], dx=dx, R_exact=R,
                R_rel=(r_mid / R - 1) if r_mid is not None else None,
                R_peak_rel=float(r_peak / R - 1), rho_peak=float(np.nanmax(prof)),
                L1_rho=_l1(fin['rho'], rho_e, vol, r < 0.5), E_change=E1 / E0 - 1)


def noh(fin, ini, gamma=5.0 / 3.0, v0=1.0, rho0=1.0):
    """Plateau: median rho in 0.3 r_s < r < 0.8 r_s against ((g+1)/(g-1))^d; shock radius
    where the profile (bins of dx/2 on [0, 2 r_s]) falls through the mean of the plateau and
    the pre-shock density, interpolated; its error in units of dx and relative to r_s."""
    d = fin['dim']
    t = fin['t']
    rs = 0.5 * (gamma - 1) * v0 * t
    dx = float((np.median(ini['m']) / rho0) ** (1.0 / d))
    r = np.sqrt((fin['x'][:, :d] ** 2).sum(1))
    rho = fin['rho']
    plateau = rho0 * ((gamma + 1) / (gamma - 1)) ** d
    med = float(np.median(rho[(r > 0.3 * rs) & (r < 0.8 * rs)]))
    thr = 0.5 * (plateau + rho0 * (1 + v0 * t / rs) ** (d - 1))
    edges = np.arange(0.0, 2 * rs + 1e-12, 0.5 * dx)
    prof = _binned(r, rho, edges)
    rc = 0.5 * (edges[1:] + edges[:-1])
    above = np.flatnonzero(prof > thr)
    R = None
    if above.size and above[-1] + 1 < len(prof):
        k = above[-1]
        R = float(rc[k] + (rc[k + 1] - rc[k]) * (prof[k] - thr) / (prof[k] - prof[k + 1]))
    return dict(N=int(len(r)), t=t, steps=fin['steps'], dx=dx, r_s_over_dx=rs / dx,
                plateau_rel=med / plateau - 1,
                R_err_dx=(R - rs) / dx if R is not None else None,
                R_rel=(R / rs - 1) if R is not None else None)


def _martin_moyce():
    from warpsph.exact.experiments import martin_moyce_front
    return martin_moyce_front()


def dam_break(t, x_max, fl0, wall0, dx, a, H):
    """Front Z = (x_max + dx/2 - x_face) / a against T = t sqrt(2 g / a), x_face the wall
    face behind the column (half-way between the innermost wall particle and the first
    fluid column at t = 0). Martin & Moyce (n^2 = 2 only): relative error of Z at their
    points with 1 <= T <= 3, as run and after one least-squares shift of T in [-0.5, 0.5];
    Ritter's dry-bed bound Z <= 1 + n sqrt(2) T: its largest excess."""
    d = fl0['dim']
    vert = d - 1
    fx = fl0['x']
    wx = wall0['x']
    left = (wx[:, 0] < fx[:, 0].min() - 0.25 * dx) & (wx[:, vert] > fx[:, vert].min()) & \
        (wx[:, vert] < fx[:, vert].max())
    if d == 3:
        left &= (wx[:, 1] > fx[:, 1].min()) & (wx[:, 1] < fx[:, 1].max())
    x_face = 0.5 * (fx[:, 0].min() + wx[left, 0].max())
    Z = (x_max + 0.5 * dx - x_face) / a
    T = t * np.sqrt(2 * G / a)
    n2 = H / a
    out = dict(N_fluid=int(len(fx)), N_wall=int(len(wx)), steps=int(len(t) - 1),
               T_end=float(T[-1]), a=a, n2=n2,
               width_eff=float(fx[:, 0].max() + 0.5 * dx - x_face),
               Z_T1=float(np.interp(1.0, T, Z)) if T[-1] >= 1 else None,
               Z_T2=float(np.interp(2.0, T, Z)) if T[-1] >= 2 else None,
               Z_T3=float(np.interp(3.0, T, Z)) if T[-1] >= 3 else None,
               Z_end=float(Z[-1]),
               ritter_excess=float(np.max(Z - (1 + np.sqrt(2 * n2) * T))))
    if abs(n2 - 2.0) > 0.05:
        out['MM_note'] = 'Martin & Moyce data are for n^2 = 2; this column has n^2 = %.3f' % n2
        return out
    Tr, Zr = _martin_moyce()
    use = (Tr >= 1.0) & (Tr <= 3.0) & (Tr <= T[-1])
    if not use.any():
        return out
    rel = lambda s: np.interp(Tr[use] - s, T, Z) / Zr[use] - 1
    shifts = np.linspace(-0.5, 0.5, 1001)
    best = shifts[int(np.argmin([np.sum(rel(s) ** 2) for s in shifts]))]
    e0, e1 = rel(0.0), rel(best)
    out.update(MM_points=int(use.sum()), MM_rms=float(np.sqrt(np.mean(e0 ** 2))),
               MM_max=float(np.max(np.abs(e0))), MM_shift_T=float(best),
               MM_rms_aligned=float(np.sqrt(np.mean(e1 ** 2))),
               MM_max_aligned=float(np.max(np.abs(e1))))
    return out


# ------------------------------------------------------------- dam break onto a box --
RHO0 = 1000.0
#: the probes in warpsph's coordinates (tank x in [0, 3.22], y in [0, 1] across, z up);
#: PySPH's dam_break_3d has the same x and z and its tank centred on y = 0
OBSTACLE_PROBES = {'P1': (2.42, 0.5, 0.021), 'P3': (2.42, 0.5, 0.101)}
Y_SHIFT = {'warpsph': 0.0, 'pysph': -0.5}
#: fewer outputs than this: no pressure series (a timing-only run)
MIN_OUTPUTS = 10


def probe_point(code, name):
    """Probe ``name`` (P1, P3) in the coordinates of ``code``."""
    x, y, z = OBSTACLE_PROBES[name]
    return (x, y + Y_SHIFT[code], z)


def pressure_series(code, run):
    """Every output's (t, steps, fluid x (N, 3), p, h) of a run, h as W(r, h) = sigma / h^3
    f(r / h) with support 2 h (warpsph: KernelH, checked against the snapshot's kernel)."""
    frames = []
    if code == 'pysph':
        d = np.load(os.path.join(run, 'plain_series.npz'))
        for k, (t, n) in enumerate(zip(d['t'], d['count'])):
            x = np.stack([d['%d_%s' % (k, c)] for c in 'xyz'], 1)
            frames.append((float(t), int(n), x, d['%d_p' % k], d['%d_h' % k]))
        return frames
    import h5py
    for path in _snapshots(run):
        with h5py.File(path, 'r') as f:
            hd, g = f['Header'].attrs, f['PartType0']
            kernel = hd['SmoothingKernel']
            kernel = kernel.decode() if isinstance(kernel, bytes) else str(kernel)
            if kernel != 'wendland_c2' or float(hd['KernelSupport']) != 2.0:
                raise ValueError('%s: kernel %s, support %s (the metric takes Wendland C2, 2 h)'
                                 % (path, kernel, hd['KernelSupport']))
            frames.append((float(hd['Time']), int(hd['Step']), g['Coordinates'][()],
                           g['Pressure'][()], g['KernelH'][()]))
    return frames


def wendland_c2(r, h):
    """3-D Wendland C2, W = 21 / (16 pi h^3) (1 - q/2)^4 (2 q + 1), q = r / h < 2 (both
    codes' kernel here: warpsph wendland_c2, PySPH WendlandQuintic)."""
    q = np.asarray(r, float) / h
    return np.where(q < 2.0, 21.0 / (16.0 * np.pi * h ** 3) * (1 - 0.5 * q) ** 4 * (2 * q + 1),
                    0.0)


def shepard_pressure(x, p, h, point):
    """sum_j p_j W(|point - x_j|, h_j) / sum_j W over the fluid particles j whose support
    (2 h_j) holds the point; NaN where none does (dry)."""
    x, p, h = (np.asarray(a, np.float64) for a in (x, p, h))
    w = wendland_c2(np.linalg.norm(x - np.asarray(point, float), axis=1), h)
    s = w.sum()
    return float(np.dot(w, p) / s) if s > 0 else float('nan')


def probe_signals(code, run, H=0.55):
    """T = t sqrt(g / H) and p / (rho0 g H) at P1 and P3 of every output (dry: 0, as the
    scene's probes), and the steps of the last output."""
    frames = pressure_series(code, run)
    T = np.array([f[0] for f in frames]) * np.sqrt(G / H)
    sig = {name: np.nan_to_num(np.array([shepard_pressure(x, p, h, probe_point(code, name))
                                         for _, _, x, p, h in frames])) / (RHO0 * G * H)
           for name in OBSTACLE_PROBES}
    return T, sig, frames[-1][1]


def impact_and_peak(T, p1):
    """Impact T: the first T where p1 reaches 0.5 (interpolated); peak: max of p1 in
    [impact - 0.3, impact + 0.7] (the definitions of warpsph's scene reference)."""
    from warpsph.scenes.dam_break_obstacle import crossing
    impact = crossing(T, p1, 0.5)
    if not np.isfinite(impact):
        return impact, float('nan'), float('nan')
    win = (T >= impact - 0.3) & (T <= impact + 0.7)
    if not win.any():
        return impact, float('nan'), float('nan')
    k = int(np.argmax(np.where(win, p1, -np.inf)))
    return impact, float(p1[k]), float(T[k])


def obstacle(code, run, H=0.55):
    """P1 and P3 from the outputs by ``shepard_pressure`` at each code's probe points, against
    Kleefsman et al. (2005): impact T and peak at P1 (``impact_and_peak``, the experiment's by
    the same code), P3's peak in P1's window; warpsph: the same from its per-step probes.csv,
    and the largest difference between those probes and the metric at the outputs."""
    from warpsph.exact.experiments import kleefsman_pressure
    T, sig, steps = probe_signals(code, run, H)
    if len(T) < MIN_OUTPUTS:  # a timing-only run: its per-step probes below, if any
        sig = {k: np.full(len(T), np.nan) for k in sig}
    Te, pe = kleefsman_pressure('P1')
    Te3, pe3 = kleefsman_pressure('P3')
    imp, peak, Tpk = impact_and_peak(T, sig['P1'])
    imp_e, peak_e, Tpk_e = impact_and_peak(Te, pe)
    win = lambda TT, i: (TT >= i - 0.3) & (TT <= i + 0.7)
    top = lambda a: float(a.max()) if a.size else float('nan')
    out = dict(steps=steps, n_outputs=int(len(T)), T_end=float(T[-1]),
               dT_outputs=float(np.mean(np.diff(T))),
               probe_P1='(%g, %g, %g)' % probe_point(code, 'P1'),
               probe_P3='(%g, %g, %g)' % probe_point(code, 'P3'),
               impact_T_P1=imp, impact_T_P1_experiment=imp_e,
               impact_T_P1_rel_error=(imp - imp_e) / imp_e,
               peak_P1=peak, T_peak_P1=Tpk, peak_P1_experiment=peak_e, T_peak_P1_experiment=Tpk_e,
               peak_P3=top(sig['P3'][win(T, imp)]) if np.isfinite(imp) else float('nan'),
               peak_P3_experiment=top(pe3[win(Te3, imp_e)]),
               series=dict(T=T.tolist(), P1=sig['P1'].tolist(), P3=sig['P3'].tolist())
               if len(T) >= MIN_OUTPUTS else None)
    if code == 'warpsph':
        Ts, own = own_probes(run, H)
        i_o, pk_o, T_o = impact_and_peak(Ts, own['P1'])
        out.update(own_impact_T_P1=i_o, own_peak_P1=pk_o, own_T_peak_P1=T_o)
        if len(T) < MIN_OUTPUTS:
            return out
        at = lambda name: np.interp(T, Ts, own[name])
        out.update(own_vs_metric_P1=float(np.max(np.abs(at('P1') - sig['P1']))),
                   own_vs_metric_P3=float(np.max(np.abs(at('P3') - sig['P3']))))
        own_o = impact_and_peak(T, at('P1'))
        out.update(own_at_outputs_impact_T_P1=own_o[0], own_at_outputs_peak_P1=own_o[1])
    return out


def own_probes(run, H=0.55):
    """warpsph's own per-step P1, P3 (RUN/probes.csv, Pa; NaN: dry, as 0) as T, p/(rho0 g H)."""
    d = np.genfromtxt(os.path.join(run, 'probes.csv'), delimiter=',', names=True)
    T = d['t'] * np.sqrt(G / H)
    return T, {k: np.nan_to_num(d[k]) / (RHO0 * G * H) for k in ('P1', 'P3')}


def analyse(case, code, run, dx=None, a=None, H=None):
    """The errors of one finished run of ``case`` (sod, sedov, noh, db2d, db3d, obstacle)."""
    if case == 'obstacle':
        return obstacle(code, run, H)
    fin = read(code, run, 'final')
    if case == 'sod':
        return sod(fin)
    ini = read(code, run, 'initial')
    if case == 'sedov':
        return sedov(fin, ini)
    if case == 'noh':
        return noh(fin, ini)
    if case in ('db2d', 'db3d'):
        t, xm = front_series(code, run, dx)
        res = dam_break(t, xm, ini, read(code, run, 'initial', 'wall'), dx, a, H)
        res['steps_file'] = fin['steps']
        return res
    raise ValueError('unknown case %r' % case)
