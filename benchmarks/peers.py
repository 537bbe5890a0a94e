#!/usr/bin/env python3
"""Peer benchmark: PySPH 1.0b2's bundled examples and SPlisHSPlasH 2.19 against warpsph on the
same problems.

    python benchmarks/peers.py setup [--pysph-venv DIR] [--splash-venv DIR] [--only CODE]
    python benchmarks/peers.py run [--cases LIST] [--codes LIST] [--threads 1,2] [--repeat K]
                                   [--quick] [--work DIR] [--out PEERS.md]
                                   [--pysph-venv DIR] [--splash-venv DIR]
    python benchmarks/peers.py report [--work DIR] [--out PEERS.md]

Set-up. Each peer goes into a venv of its own (default ~/.cache/warpsph-peers/pysph-venv and
~/.cache/warpsph-peers/splash-venv), not into warpsph's, so that ``pip install -e ".[test]"``
stays as it is (``--only pysph`` / ``--only splash`` sets up one of them). For PySPH ``setup``
runs

    python3 -m venv DIR
    DIR/bin/pip install wheel setuptools numpy Cython mako cyarray compyle pytools
    DIR/bin/pip install --no-build-isolation pysph==1.0b2

(on these machines the --no-build-isolation build needs ``wheel`` in the venv: without it the
metadata step fails with "invalid command 'bdist_wheel'"). A plain ``pip install
pysph==1.0b2`` (build isolation) also built in a fresh venv (4.5 min), so the extra
``pip install -e ".[peers]"`` works too: then pass ``--pysph-venv .venv``. PySPH compiles each
example's equations with Cython and the system C compiler on first use (cached in ~/.pysph).
For SPlisHSPlasH (Bender et al.; its Python bindings, a manylinux wheel, single precision,
OpenMP) it runs

    python3 -m venv DIR
    DIR/bin/pip install pysplishsplash==2.19.0 numpy

and checks the import. On Debian 12 ``import pysplishsplash`` segfaults in __glDispatchInit
(the wheel's bundled libGLdispatch called from the system libGLX, which the wheel's libGLU
pulls in through the system libGL); preloading the system one fixes it, so every SPlisHSPlasH
child runs with LD_PRELOAD=/lib/x86_64-linux-gnu/libGLdispatch.so.0 (where that file exists).
SPlisHSPlasH runs through ``peers_splash.py`` (its python), which writes the scene (the
Martin & Moyce dam break of the project's stand-alone harness, ../shared/bench/splishsplash),
runs it headless and keeps the volume map of the tank it generates in WORK/splash-cache: the
warm-up run generates it (10-30 s), the timed runs load it (as warpsph's timed runs reuse the
kernels compiled in its warm-up).

Timing. Every job is a subprocess: process CPU time is the getrusage(RUSAGE_CHILDREN)
delta (user + sys, all threads), wall time is time.monotonic around it. The jobs of a case
run alternately (A B A B ... for --repeat K), after one untimed warm-up run of every job
(PySPH's Cython build, Warp's kernel compilation, SPlisHSPlasH's volume map). 1 thread:
PySPH's serial build, warpsph ``--threads 1``; 2 threads: PySPH ``--openmp``, warpsph
``--threads 2``; SPlisHSPlasH (OpenMP) by OMP_NUM_THREADS alone; every job runs with
OMP_NUM_THREADS = OPENBLAS_NUM_THREADS = MKL_NUM_THREADS = the thread count. During each run
the machine's foreign load (CPU of /proc/stat minus the job's own) and os.getloadavg are
recorded, and the job's threads' CPU time is sampled from /proc/PID/task/*/stat (busy
threads: above 10 % of the wall time).

Errors. PySPH's outputs are converted to plain arrays by ``peers_pysph.py plain`` (run with
PySPH's python), ``peers_splash.py`` writes the same plain arrays in its run; every error of
every code is then computed by ``peer_metrics.py``. The dam breaks: the surge front against
Martin & Moyce (as run and after one fitted shift of T) from x_max of the fluid after every
step, and the density deviation from rho0: over the run from the fluid's per-step rho_min and
rho_max (the largest compression rho_max / rho0 - 1 and rarefaction 1 - rho_min / rho0), at
the end max and mean |rho / rho0 - 1| of the final output's fluid. In the
obstacle case (dam break onto a box) both codes record the face sensors P1-P4 every step by
one probe formula (``peer_metrics.face_pressure``; warpsph's probe kernel is checked against
it on its snapshots), and ``report`` also draws peers_obstacle.png beside the report.

Results go to WORK/runs.jsonl (one record per run; default WORK: runs/peers, runs/peers-quick
with --quick) and the report to --out (default benchmarks/PEERS.md; WORK/PEERS.md with
--quick). --quick shortens t_end to check the harness in a few minutes. --codes (pysph,
warpsph, splash) runs only those codes' jobs of the cases (e.g. db2d without PySPH). Cases with
SPlisHSPlasH: db2d (the main job: PySPH, warpsph, SPlisHSPlasH WCSPH at warpsph's c0 and
DFSPH at its default tolerances) and db3d20 (the 3-D dam break at dx = a/20: warpsph and
SPlisHSPlasH; PySPH's 3-D example is another problem, see db3d). Ratios: peer / warpsph
(above 1: warpsph is faster), each peer against the case's first warpsph job.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import resource
import shutil
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DEFAULT_VENV = os.path.join(os.path.expanduser('~'), '.cache', 'warpsph-peers', 'pysph-venv')
PYSPH_HELPER = os.path.join(HERE, 'peers_pysph.py')
DEFAULT_SPLASH_VENV = os.path.join(os.path.expanduser('~'), '.cache', 'warpsph-peers',
                                   'splash-venv')
SPLASH_HELPER = os.path.join(HERE, 'peers_splash.py')
#: preloaded for every SPlisHSPlasH child where it exists (see the docstring)
GLDISPATCH = '/lib/x86_64-linux-gnu/libGLdispatch.so.0'
SPLASH_SETUP_COMMANDS = [
    ['{py}', '-m', 'venv', '{venv}'],
    ['{venv}/bin/pip', 'install', 'pysplishsplash==2.19.0', 'numpy'],
]
CODES = ('pysph', 'warpsph', 'splash')
SETUP_COMMANDS = [
    ['{py}', '-m', 'venv', '{venv}'],
    ['{venv}/bin/pip', 'install', 'wheel', 'setuptools', 'numpy', 'Cython', 'mako', 'cyarray',
     'compyle', 'pytools'],
    ['{venv}/bin/pip', 'install', '--no-build-isolation', 'pysph==1.0b2'],
]


def fail(msg, code=2):
    print('peers.py: error: ' + msg, file=sys.stderr)
    sys.exit(code)


# ------------------------------------------------------------------------------- cases --
def P(case, args, quick):
    """A PySPH job: peers_pysph.py case CASE ARGS (quick: ARGS with --tf QUICK)."""
    return dict(code='pysph', case=case, args=args, quick=quick)


def W(scene, sets, precision, quick):
    """A warpsph job: warpsph run SCENE --set ... (quick: t_end=QUICK)."""
    return dict(code='warpsph', scene=scene, sets=sets, precision=precision, quick=quick)


def S(solver, dim, quick):
    """A SPlisHSPlasH job: peers_splash.py case SOLVER DIM (quick: --tf QUICK)."""
    return dict(code='splash', solver=solver, dim=dim, args='%s dim=%d' % (solver, dim),
                precision='float32 (the wheel)', quick=quick)


F53 = '1.6666666666666667'
# case -> (metric, description, [(label, job)]); the first warpsph job is the one compared
# in the summary (Sod: the one with about PySPH's particle count; warpsph's n_left counts the
# left state's particles in its own lattice, PySPH's another). Dam breaks: a = column width
# along x, H = column height (metric inputs).
CASES = {
    'sod720': ('sod', 'Sod tube, about 720 particles in [-0.5, 0.5], t 0.15', [
        ('PySPH nl640', P('sod', '--nl 640', 0.03)),
        ('warpsph nl440', W('shock-tube', 'n_left=440 t_end=0.15', 'float64', 0.03)),
        ('warpsph nl640', W('shock-tube', 'n_left=640 t_end=0.15', 'float64', 0.03)),
    ]),
    'sod2880': ('sod', 'Sod tube, about 2880 particles in [-0.5, 0.5], t 0.15', [
        ('PySPH nl2560', P('sod', '--nl 2560', 0.03)),
        ('warpsph nl1760', W('shock-tube', 'n_left=1760 t_end=0.15', 'float64', 0.03)),
        ('warpsph nl2560', W('shock-tube', 'n_left=2560 t_end=0.15', 'float64', 0.03)),
    ]),
    'sedov': ('sedov', 'Sedov 2-D, 104^2 = 10 816 particles, t 0.1', [
        ('PySPH', P('sedov', '', 0.01)),
        ('warpsph', W('sedov', 'dim=2 n=104 t_end=0.1 gamma=' + F53, 'float64', 0.01)),
    ]),
    'noh': ('noh', 'Noh 2-D, r_s / dx = 10 at t_end', [
        ('PySPH', P('noh', '', 0.02)),
        ('warpsph', W('noh', 'dim=2 n=100 t_end=0.3', 'float64', 0.03)),
    ]),
    'db2d': ('db2d', 'dam break 2-D, dx 0.02, t 0.68 s', [
        ('PySPH', dict(P('db2d', '--dx 0.02 --tf 0.68', 0.1), a=1.0, H=2.0, dx=0.02)),
        ('warpsph f32', dict(W('dam-break', '', 'float32', 0.1), a=1.0, H=2.0, dx=0.02)),
        ('warpsph f64', dict(W('dam-break', '', 'float64', 0.1), a=1.0, H=2.0, dx=0.02)),
        ('warpsph DFSPH', dict(W('dam-break', 'solver=dfsph', 'float32', 0.1), a=1.0, H=2.0,
                               dx=0.02)),
        ('SPlisHSPlasH WCSPH', dict(S('wcsph', 2, 0.1), a=1.0, H=2.0, dx=0.02)),
        ('SPlisHSPlasH DFSPH', dict(S('dfsph', 2, 0.1), a=1.0, H=2.0, dx=0.02)),
    ]),
    'blas': ('sedov', 'warpsph without the thread variables (Sedov 2-D as above)', [
        ('warpsph', W('sedov', 'dim=2 n=104 t_end=0.1 gamma=' + F53, 'float64', 0.01)),
        ('warpsph, no thread env', dict(W('sedov', 'dim=2 n=104 t_end=0.1 gamma=' + F53,
                                          'float64', 0.01), bare_env=True)),
    ]),
    'omp': ('db2d', 'PySPH with OMP_WAIT_POLICY=PASSIVE (dam break 2-D as above)', [
        ('PySPH', dict(P('db2d', '--dx 0.02 --tf 0.68', 0.1), a=1.0, H=2.0, dx=0.02)),
        ('PySPH, passive wait', dict(P('db2d', '--dx 0.02 --tf 0.68', 0.1), a=1.0, H=2.0,
                                     dx=0.02, extra_env={'OMP_WAIT_POLICY': 'PASSIVE'})),
    ]),
    'db3d': ('db3d', 'dam break 3-D, dx 0.1, t 0.68 s (different geometries, see below)', [
        ('PySPH', dict(P('db3d', '--dx 0.1 --tf 0.68', 0.1), a=1.228, H=0.55, dx=0.1)),
        ('warpsph', dict(W('dam-break', 'dim=3 dx=0.1', 'float32', 0.1), a=1.0, H=2.0,
                         dx=0.1)),
    ]),
    'db3d20': ('db3d', 'dam break 3-D, dx a/20 = 0.05, t 0.68 s (warpsph and SPlisHSPlasH)', [
        ('warpsph', dict(W('dam-break', 'dim=3 dx=0.05', 'float32', 0.1), a=1.0, H=2.0,
                         dx=0.05)),
        ('warpsph DFSPH', dict(W('dam-break', 'dim=3 dx=0.05 solver=dfsph', 'float32', 0.1),
                               a=1.0, H=2.0, dx=0.05)),
        ('SPlisHSPlasH WCSPH', dict(S('wcsph', 3, 0.1), a=1.0, H=2.0, dx=0.05)),
        ('SPlisHSPlasH DFSPH', dict(S('dfsph', 3, 0.1), a=1.0, H=2.0, dx=0.05)),
    ]),
    # both record the face sensors every step (one probe formula); PySPH writes outputs only at
    # its example's times, warpsph its first and last
    'obstacle': ('obstacle', 'dam break onto a box 3-D (Kleefsman et al. 2005), dx 0.04, '
                 't 6 s', [
                     ('PySPH', dict(P('obstacle', '--dx 0.04 --tf 6', 0.5), pfreq=10**6,
                                    H=0.55, dx=0.04)),
                     ('warpsph', dict(W('dam-break-obstacle', 'dx=0.04 t_end=6', 'float32',
                                        0.5), H=0.55, dx=0.04)),
                 ]),
}
ORDER = list(CASES)
_SPLASH_DB = (
    'SPlisHSPlasH 2.19 (`peers_splash.py`; the scenes of the project\'s stand-alone harness): '
    'the column of exactly a x 2a (x 1 m in 3-D) particles at spacing dx, its first layer 2 dx '
    '(4 r) from the tank mesh\'s walls as in its DamBreakModel.json (a volume map counts a soft '
    'layer of one support radius as wall: closer starts are over-dense), walls as a volume map '
    '(no wall particles: its particle counts and costs per particle-step are the fluid\'s only), '
    'cubic spline with support 2 dx, standard viscosity 0.01, single precision (the wheel). '
    'WCSPH: Tait exponent 7 at warpsph\'s c0 = 10 sqrt(2 g H) = 62.6 m/s (stiffness rho0 c0^2 / '
    '7), dt = 0.4 dx / c0 (its CFL rule has no sound speed); it clamps its stored density to rho0 '
    'from below (its rarefaction reads 0). DFSPH: its defaults (density error 0.05 %, divergence '
    'error 0.1 %, 2 to 100 iterations, dt <= 0.005 s by CFL); density by summation, so its '
    'free-surface particles read low (rarefaction). Its front is measured from the mesh face (x '
    '= 0): the column starts 1.5 r further out (its "column width" 1 + 3 r / a). loop: its steps '
    '2 ... N inside the process; the volume map generated in the warm-up run, loaded by the timed '
    'runs. Density, every code by `peer_metrics.density_deviation`, rho0 = 1000: over the run '
    '(steps 1 ... N, from each code\'s per-step density range: warpsph\'s diagnostics.csv, PySPH '
    'and SPlisHSPlasH recorded after every step) the largest compression max(rho_max / rho0 - 1) '
    'and rarefaction max(1 - rho_min / rho0); at the end (the final output\'s fluid) max and mean '
    '|rho / rho0 - 1| and the mean compression mean(max(rho / rho0 - 1, 0)).')
_SOD = ('PySPH: `sod_shocktube.py` unchanged: ADKE scheme, Gaussian kernel, fixed dt 1e-4, '
        'equal masses on [-0.5, 0.5] with mirror walls (ghosts dropped). warpsph: '
        '`shock-tube`, cubic spline, adaptive h (eta 1.2), Monaghan viscosity (1, 2), adaptive '
        'dt, equal masses; the tube is extended by buffers of the end states instead of walls, '
        'so a run holds more particles than the measured [-0.5, 0.5]: n_left = PySPH\'s nl '
        'gives the same spacing, the smaller n_left about the same total. Errors over '
        '[-0.5, 0.5] only, against the exact Riemann solution.')
NOTES = {
    'sod720': _SOD, 'sod2880': _SOD,
    'sedov': 'PySPH: `sedov.py` unchanged: the bundled ndspmhd initial conditions (104^2 '
             'lattice), MPM scheme (Gaussian kernel, adaptive h, hfact 1.2, viscosity switches), '
             'fixed dt 1e-4. warpsph: `sedov dim=2 n=104`: 104^2 lattice in the unit box, energy '
             '1 deposited with kernel weights, cubic spline, adaptive h and dt (cfl 0.15). The '
             'similarity solution of each run uses that run\'s own initial energy.',
    'noh': 'PySPH: `noh.py` unchanged (its plots skipped): CRKSPH scheme, 100^2 particles on the '
           'square [-1, 1]^2 (dx 0.02), fixed dt 1e-3 to t 0.6 (r_s 0.2). warpsph: `noh dim=2 '
           'n=100`: the ball r < 0.5 of a lattice of dx 0.01 to t 0.3 (r_s 0.1), viscosity on '
           'reconstructed velocities. Both r_s = 10 dx; gamma 5/3, inflow speed 1.',
    'db2d': 'PySPH: `dam_break_2d.py` with its bug fixed (the example sets m and h from its '
            'module dx = 0.03 whatever --dx says: 2.25 times the mass at dx 0.02; here m = dx^2 '
            'rho0, h = 1.3 dx): WCSPH scheme (Tait, Wendland quintic, h updated with density, '
            'alpha 0.1, PEC integrator, adaptive dt), 4 layers of wall particles, tank 4 m long, '
            'a column of 51 x 101 particles (1.02 x 2.02 m of water). warpsph: the defaults of '
            '`warpsph run dam-break` (float32; float64 beside it): a column of 50 x 100 (1 x 2 '
            'm), Wendland C2 h = 1.5 dx, delta-SPH, Adami walls, tank 4 x 3 m. Front: Z = (x_max '
            '+ dx/2 - wall face) / a, a = 1 m; Martin & Moyce: relative error of Z at their '
            'points in 1 <= T <= 3, as run and after one fitted shift of T. ' + _SPLASH_DB,
    'db3d': 'Different problems at the same dx. PySPH: `dam_break_3d.py` unchanged is the '
            'SPHERIC test 2 (Kleefsman et al. 2005): tank 3.22 x 1 x 1 m, a column 1.228 m long, '
            '1 m wide, 0.55 m high (n^2 = 0.45), a box obstacle at x = 2.5 m, WCSPH (Wendland '
            'quintic, h = 1.3 dx, alpha 0.25, EPEC, adaptive dt), lattice walls; at dx 0.1 the '
            'column is only 5 particles high. warpsph: `dam-break dim=3 dx=0.1`: the 2-D problem '
            'extruded, a column 1 x 2 m across the 1 m wide tank 4 x 3 m, Adami walls (float32). '
            'Martin & Moyce (n^2 = 2) apply to warpsph only; the Kleefsman pressure data are not '
            'used here (the obstacle case compares both codes on them). Compare the cost per particle-step rather than the run times.',
    'db3d20': 'The same problem in both codes at dx = a/20 = 0.05 m: a column 1 m long, 2 m '
              'high and 1 m across (20 x 40 x 20 = 16 000 particles) at rest against the left '
              'wall of a tank 4 m long and 3 m high. warpsph: `dam-break dim=3 dx=0.05` '
              '(float32): tank 1 m wide, Adami walls. SPlisHSPlasH: its tank mesh 1 + 6 r = '
              '1.15 m wide (the first layer 4 r from every wall). Front and density as in db2d. '
              + _SPLASH_DB + ' PySPH is not run here: its 3-D dam break is another problem '
              '(db3d).',
    'blas': 'A diagnostic, not a comparison: the same warpsph job with OMP_NUM_THREADS, '
            'OPENBLAS_NUM_THREADS and MKL_NUM_THREADS set to the thread count (as every other '
            'job here) and with them unset. Busy threads: threads of the process above 10 % '
            'of its wall time, from /proc/PID/task/*/stat.',
    'obstacle': 'The same experiment (Kleefsman et al. 2005, SPHERIC test 2) at the same dx '
                '= 0.04 m, both to t = 6 s. PySPH: `dam_break_3d.py` unchanged (its '
                'post-processing not run): WCSPH, Tait (gamma 7, c0 = 10 sqrt(2 g H) = 32.9 '
                'm/s), Wendland C2 (PySPH\'s "WendlandQuintic") with fixed h = 1.3 dx, continuity '
                'density without delta-SPH, Monaghan viscosity alpha 0.25 also against the walls, '
                'XSPH (eps 0.5), walls of lattice layers whose density follows the continuity '
                'equation (Hughes-Graham correction: never below rho0), EPEC (2 evaluations a '
                'step), adaptive dt (cfl 0.3); its geometry the lattice x = -dx + k dx with the '
                'tank centred on y = 0 and its box 0.16 x 0.4 x 0.161 with its front at x = 2.42 '
                '(the experiment\'s is at 2.3955: about 5 ms later). warpsph: '
                '`dam-break-obstacle` defaults (float32): Tait, the same c0, Wendland C2 with h = '
                '1.5 dx, delta-SPH (0.1), Monaghan viscosity alpha 0.02 between fluid particles '
                'only (free-slip walls), Adami walls of 2 layers with the no-penetration '
                'condition, every face where the experiment has it, a single-evaluation step, '
                'adaptive dt (cfl 0.25). Sensors: P1-P4 on each code\'s box face (z = 0.021, '
                '0.061, 0.101, 0.141 m, 0.176 m from the box\'s side edge), the pressure every '
                'step by `peer_metrics.face_pressure` (the fluid\'s pressure carried to the '
                'point with its hydrostatic term, from the fluid in front of the face; warpsph\'s '
                'own probe kernel computes the same, checked on its snapshots), against the '
                'experiment\'s raw 1 kHz series by `warpsph.exact.impact` (arrival at 0.5 rho g '
                'H, 5 ms peak, means over 0.6-1.6 and 1.6-4.0 s, impulse over 0-6 s, noise: rms '
                'about a 50 ms average over 0.6-1.6 s).',
    'omp': 'A diagnostic, not a comparison: PySPH\'s OpenMP build with libgomp\'s default wait '
           'policy (threads spin at barriers before sleeping) and with OMP_WAIT_POLICY=PASSIVE, '
           'on the shared machine: with other processes on the cores, a thread that waits at '
           'a barrier for a descheduled one costs CPU and wall time.',
}


# ------------------------------------------------------------------------------ running --
def cpu_busy_s():
    with open('/proc/stat') as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) / os.sysconf('SC_CLK_TCK')


class ThreadSampler(threading.Thread):
    """Samples the CPU time of every thread of a process from /proc/PID/task/*/stat."""

    def __init__(self, pid, period=0.5):
        super().__init__(daemon=True)
        self.pid, self.period, self.done = pid, period, threading.Event()
        self.threads = {}  # tid -> [name, cpu s]

    def sample(self):
        tick = os.sysconf('SC_CLK_TCK')
        base = '/proc/%d/task' % self.pid
        try:
            tids = os.listdir(base)
        except OSError:
            return
        for tid in tids:
            try:
                with open('%s/%s/stat' % (base, tid)) as f:
                    s = f.read()
            except OSError:
                continue
            name = s[s.index('(') + 1:s.rindex(')')]
            fields = s[s.rindex(')') + 2:].split()
            cpu = (int(fields[11]) + int(fields[12])) / tick  # utime, stime
            self.threads[tid] = [name, max(cpu, self.threads.get(tid, [0, 0.0])[1])]

    def run(self):
        while not self.done.wait(self.period):
            self.sample()


def preload_gldispatch(env):
    """``env`` with the system libGLdispatch preloaded where it exists (SPlisHSPlasH's import
    work-around, see the docstring)."""
    if os.path.exists(GLDISPATCH):
        env['LD_PRELOAD'] = ' '.join(x for x in (GLDISPATCH, env.get('LD_PRELOAD')) if x)
    return env


def job_command(job, outdir, threads, quick, warm, pysph_python, splash=None):
    """The command line and environment of a job; ``splash``: (SPlisHSPlasH's python, the
    volume-map cache folder)."""
    env = dict(os.environ)
    for k in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
        if job.get('bare_env'):  # the diagnostic job: as a user's shell would run it
            env.pop(k, None)
        else:
            env[k] = str(threads)
    env.update(job.get('extra_env', {}))
    if job['code'] == 'pysph':
        args = job['args'].split()
        if quick:
            args += ['--tf', str(job['quick'])]
        cmd = [pysph_python, PYSPH_HELPER, 'case', job['case']] + args + \
            ['-q', '-d', outdir, '--pfreq', str(job.get('pfreq', 1000000000))]
        if warm:
            cmd += ['--max-steps', '2', '--disable-output']
        if threads > 1:
            cmd.append('--openmp')
    elif job['code'] == 'splash':
        preload_gldispatch(env)
        python, cache = splash or ('python3', None)
        tf = '0.001' if warm else str(job['quick']) if quick else '0.68'
        cmd = [python, SPLASH_HELPER, 'case', job['solver'], str(job['dim']), outdir, '--tf', tf]
        if cache:
            cmd += ['--cache', cache]
    else:
        sets = dict(s.split('=', 1) for s in job['sets'].split())
        if quick:
            sets['t_end'] = str(job['quick'])
        if warm:
            sets['t_end'] = '0.001'
        cmd = [warpsph_exe(), 'run', job['scene']]
        for k, v in sets.items():
            cmd += ['--set', '%s=%s' % (k, v)]
        cmd += ['--out', outdir, '--overwrite', '--quiet',
                '--outputs', str(1 if warm else job.get('outputs', 1)),
                '--threads', str(threads), '--precision', job['precision']]
    return cmd, env


def run_job(job, outdir, threads, quick=False, warm=False, pysph_python='python3', splash=None):
    """Runs one job; returns its record (timing, load, threads, the code's own figures)."""
    if os.path.exists(outdir):
        shutil.rmtree(outdir)
    os.makedirs(os.path.dirname(outdir), exist_ok=True)
    cmd, env = job_command(job, outdir, threads, quick, warm, pysph_python, splash)
    log = open(outdir + '.log', 'w')
    load0 = os.getloadavg()
    busy0 = cpu_busy_s()
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
    sampler = ThreadSampler(proc.pid)
    sampler.start()
    rc = proc.wait()
    wall = time.monotonic() - t0
    sampler.done.set()
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    busy1 = cpu_busy_s()
    log.close()
    user, sys_ = ru1.ru_utime - ru0.ru_utime, ru1.ru_stime - ru0.ru_stime
    threads_cpu = sorted(sampler.threads.values(), key=lambda x: -x[1])
    rec = dict(code=job['code'], threads=threads, warm=warm, quick=quick, rc=rc,
               cmd=' '.join(cmd), env={k: env.get(k) for k in (
                   'OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'OMP_WAIT_POLICY') + (
                       ('LD_PRELOAD',) if job['code'] == 'splash' else ())},
               outdir=os.path.relpath(outdir, ROOT), cpu=user + sys_, user=user, sys=sys_,
               wall=wall, foreign_cores=(busy1 - busy0 - user - sys_) / wall,
               loadavg_before=load0[0], loadavg_after=os.getloadavg()[0],
               start=datetime.datetime.now().astimezone().isoformat(timespec='seconds'),
               n_threads_seen=len(threads_cpu),
               busy_threads=[[n, round(c, 2)] for n, c in threads_cpu if c > 0.1 * wall])
    if job['code'] == 'pysph':
        import glob
        import re
        for path in glob.glob(os.path.join(outdir, '*.log')):
            with open(path) as f:
                text = f.read()
            took = re.findall(r'Run took: ([\d.]+)', text)
            if took:
                rec['loop_s'] = float(took[-1])
    elif job['code'] == 'splash':
        path = os.path.join(outdir, 'splash.json')
        if os.path.exists(path):
            with open(path) as f:
                r = json.load(f)
            loop = (r.get('timing') or {}).get('loop') or {}
            rec.update(loop_s=loop.get('wall'), steps=r.get('steps'), n_particles=r.get('n_fluid'),
                       dt_mean=r.get('dt_mean'), iterations_mean=r.get('iterations_mean'),
                       divergence_iterations_mean=r.get('divergence_iterations_mean'),
                       map_file=r.get('map_file'))
    else:
        path = os.path.join(outdir, 'report.json')
        if os.path.exists(path):
            with open(path) as f:
                r = json.load(f)
            rec.update(loop_s=r.get('stepping_time_s'), steps=r.get('steps'),
                       n_particles=r.get('n_particles'), status=r.get('status'))
    return rec


def errors_of(metric, job, rec, pysph_python):
    """The run's errors through peer_metrics (PySPH: converted to plain arrays first;
    SPlisHSPlasH wrote them in its run)."""
    outdir = os.path.join(ROOT, rec['outdir'])
    if job['code'] == 'pysph':
        p = subprocess.run([pysph_python, PYSPH_HELPER, 'plain', outdir],
                           capture_output=True, text=True)
        if p.returncode:
            return dict(metric_error=(p.stderr or p.stdout).strip().splitlines()[-1:])
    sys.path.insert(0, HERE)
    import peer_metrics
    try:
        return peer_metrics.analyse(metric, job['code'], outdir, dx=job.get('dx'),
                                    a=job.get('a'), H=job.get('H'))  # rho0: 1000 everywhere
    except Exception as e:  # recorded, not hidden: the report shows it
        return dict(metric_error='%s: %s' % (type(e).__name__, e))


def warpsph_exe():
    """The warpsph entry point beside this python (its venv), else on PATH."""
    path = os.path.dirname(sys.executable) + os.pathsep + os.environ.get('PATH', '')
    return shutil.which('warpsph', path=path) or fail(
        'no warpsph entry point: run with the python of warpsph\'s venv')


#: each peer's venv: its name in messages and the setup command that creates it
PEER_VENVS = {'pysph': ('PySPH', 'setup', '--pysph-venv'),
              'splash': ('SPlisHSPlasH', 'setup --only splash', '--splash-venv')}


def peer_python(code, venv, required=True):
    """The python of ``code``'s venv (pysph, splash); None where it is missing and not
    ``required``, else one error line."""
    py = os.path.join(venv, 'bin', 'python')
    if not os.path.exists(py):
        if not required:
            return None
        name, setup, option = PEER_VENVS[code]
        fail('no %s venv at %s: run "python benchmarks/peers.py %s" first (or give %s)'
             % (name, venv, setup, option))
    return py


def selected_jobs(case, codes):
    """The (label, job) of ``case`` whose code is in ``codes``."""
    return [(lab, job) for lab, job in CASES[case][2] if job['code'] in codes]


def cmd_run(o):
    cases = parse_cases(o.cases)
    threads = parse_threads(o.threads)
    if o.repeat < 1:
        fail('--repeat must be >= 1')
    codes = parse_codes(o.codes)
    empty = [c for c in cases if not selected_jobs(c, codes)]
    if empty:
        fail('case %s has no job of the codes %s' % (', '.join(empty), ','.join(codes)))
    used = {job['code'] for c in cases for _, job in selected_jobs(c, codes)}
    py = peer_python('pysph', o.pysph_venv, 'pysph' in used)
    spy = peer_python('splash', o.splash_venv, 'splash' in used)
    if 'warpsph' in used:
        warpsph_exe()
    work = o.work or os.path.join(ROOT, 'runs', 'peers-quick' if o.quick else 'peers')
    splash = (spy, os.path.join(os.path.abspath(work), 'splash-cache'))
    out = o.out or (os.path.join(work, 'PEERS.md') if o.quick else
                    os.path.join(HERE, 'PEERS.md'))
    os.makedirs(work, exist_ok=True)
    db = os.path.join(work, 'runs.jsonl')
    with open(os.path.join(work, 'commands.txt'), 'a') as f:
        f.write('%s  %s\n' % (datetime.datetime.now().isoformat(timespec='seconds'),
                              ' '.join(['python', 'benchmarks/peers.py'] + sys.argv[1:])))
    for case in cases:
        metric, _, _ = CASES[case]
        jobs = selected_jobs(case, codes)
        for thr in threads:
            if not o.no_warm:
                for label, job in jobs:
                    d = os.path.join(work, 'out', 'warm', case, '%s_t%d' % (slug(label), thr))
                    rec = run_job(job, d, thr, o.quick, True, py, splash)
                    print('warm  %-8s %-20s t%d rc %d cpu %.1f s wall %.1f s' % (
                        case, label, thr, rec['rc'], rec['cpu'], rec['wall']), flush=True)
                    if rec['rc']:
                        print('      see %s.log' % d, flush=True)
            for rep in range(o.repeat):
                for label, job in jobs:
                    d = os.path.join(work, 'out', case, '%s_t%d_r%d' % (slug(label), thr, rep))
                    rec = run_job(job, d, thr, o.quick, False, py, splash)
                    rec.update(case=case, label=label, rep=rep)
                    if rec['rc'] == 0:
                        rec['errors'] = errors_of(metric, job, rec, py)
                    with open(db, 'a') as f:
                        f.write(json.dumps(rec) + '\n')
                    print('%-8s %-20s t%d r%d rc %d cpu %.2f s wall %.2f s foreign %.2f '
                          'busy threads %d' % (case, label, thr, rep, rec['rc'], rec['cpu'],
                                               rec['wall'], rec['foreign_cores'],
                                               len(rec['busy_threads'])), flush=True)
        write_report(work, out, py, spy)
    print('report -> %s' % os.path.relpath(out))


def slug(label):
    return label.replace(' ', '_')


def parse_cases(text):
    if text in ('all', ''):
        return ORDER
    cases = [c.strip() for c in text.split(',') if c.strip()]
    bad = [c for c in cases if c not in CASES]
    if bad:
        fail('unknown case %s (cases: %s, or all)' % (', '.join(bad), ', '.join(ORDER)))
    return cases


def parse_codes(text):
    codes = [c.strip() for c in text.split(',') if c.strip()] if text not in ('all', '') \
        else list(CODES)
    bad = [c for c in codes if c not in CODES]
    if bad or not codes:
        fail('unknown code %s (codes: %s, or all)' % (', '.join(bad) or repr(text),
                                                      ', '.join(CODES)))
    return codes


def parse_threads(text):
    try:
        t = [int(x) for x in text.split(',')]
    except ValueError:
        t = [0]
    if not t or min(t) < 1:
        fail('--threads takes a comma-separated list of positive integers, got %r' % text)
    return t


def _setup_venv(commands, venv, python):
    for c in commands:
        c = [a.format(py=sys.executable if python is None else python, venv=venv) for a in c]
        if c[1:3] == ['-m', 'venv'] and os.path.exists(os.path.join(venv, 'bin', 'python')):
            continue
        print('+ ' + ' '.join(c), flush=True)
        if subprocess.run(c).returncode:
            fail('setup step failed: ' + ' '.join(c), 1)


def cmd_setup(o):
    if o.only in (None, 'pysph'):
        venv = o.pysph_venv
        _setup_venv(SETUP_COMMANDS, venv, o.python)
        p = subprocess.run([os.path.join(venv, 'bin', 'python'), '-c',
                            'import pysph; print(pysph.__version__)'], capture_output=True,
                           text=True)
        if p.returncode:
            fail('PySPH does not import in %s: %s' % (venv, p.stderr.strip().splitlines()[-1:]),
                 1)
        print('PySPH %s in %s' % (p.stdout.strip(), venv))
    if o.only in (None, 'splash'):
        venv = o.splash_venv
        _setup_venv(SPLASH_SETUP_COMMANDS, venv, o.python)
        env = preload_gldispatch(dict(os.environ))
        p = subprocess.run([os.path.join(venv, 'bin', 'python'), '-c',
                            'import importlib.metadata as m, pysplishsplash; '
                            'print(m.version("pysplishsplash"))'], capture_output=True,
                           text=True, env=env)
        if p.returncode:
            why = (p.stderr.strip().splitlines() or ['exit status %d' % p.returncode])[-1]
            fail('pysplishsplash does not import in %s (LD_PRELOAD=%s): %s' % (
                venv, env.get('LD_PRELOAD', ''), why), 1)
        print('SPlisHSPlasH (pysplishsplash) %s in %s%s' % (
            p.stdout.strip(), venv, ', LD_PRELOAD=' + GLDISPATCH if os.path.exists(GLDISPATCH)
            else ''))


# ------------------------------------------------------------------------------- report --
def _versions(py, pkgs):
    code = ('import importlib.metadata as m, platform, json\nout = {"python": '
            'platform.python_version()}\nfor p in %r:\n    try:\n        out[p] = '
            'm.version(p)\n    except Exception:\n        out[p] = None\nprint(json.dumps(out))'
            % (pkgs,))
    if not py:
        return {}
    p = subprocess.run([py, '-c', code], capture_output=True, text=True)
    return json.loads(p.stdout) if p.returncode == 0 else {}


def machine(py, spy=None):
    cpu = '?'
    with open('/proc/cpuinfo') as f:
        for line in f:
            if line.startswith('model name'):
                cpu = line.split(':', 1)[1].strip()
                break
    gcc = subprocess.run(['gcc', '--version'], capture_output=True, text=True).stdout
    return dict(cpu=cpu, cores=os.cpu_count(), kernel=platform.release(),
                gcc=gcc.splitlines()[0] if gcc else None,
                warpsph_side=_versions(sys.executable, ['warp-lang', 'numpy', 'warpsph']),
                pysph_side=_versions(py, ['pysph', 'Cython', 'numpy', 'compyle', 'cyarray']),
                splash_side=_versions(spy, ['pysplishsplash', 'numpy']))


def fmt(v, nd=3):
    if v is None:
        return '-'
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
            return '%.*e' % (nd - 1, v)
        return '%.*g' % (nd + 1, v)
    return str(v)


ERROR_ROWS = {
    'sod': [('N_tube', 'particles in [-0.5, 0.5]'), ('L1_rho', 'L1 rho'), ('L1_u', 'L1 u'),
            ('L1_p', 'L1 p'),
            ('p_star_rel', 'p* rel. error'), ('u_star_rel', 'u* rel. error')],
    'sedov': [('R_rel', 'shock radius rel. error'), ('R_peak_rel', 'density peak radius rel. '
                                                                   'error'),
              ('rho_peak', 'binned peak rho (exact 4)'), ('L1_rho', 'L1 rho, r < 0.5'),
              ('E_change', 'energy change')],
    'noh': [('r_s_over_dx', 'r_s / dx'), ('plateau_rel', 'plateau rho rel. error'),
            ('R_err_dx', 'shock radius error / dx'), ('R_rel', 'shock radius rel. error')],
    'db2d': [('width_eff', 'column width (particles x dx)'), ('Z_T1', 'Z(T=1)'),
             ('Z_T2', 'Z(T=2)'), ('Z_T3', 'Z(T=3)'), ('MM_rms', 'vs M&M rms, as run'),
             ('MM_max', 'vs M&M max, as run'), ('MM_shift_T', 'fitted shift in T'),
             ('MM_rms_aligned', 'vs M&M rms, aligned'),
             ('MM_max_aligned', 'vs M&M max, aligned'),
             ('ritter_excess', 'max excess over Ritter'),
             ('rho_over_max_run', 'density: max compression over the run, rho_max / rho0 - 1'),
             ('rho_under_max_run', 'density: max rarefaction over the run, 1 - rho_min / rho0'),
             ('rho_dev_max_end', 'density: max abs(rho / rho0 - 1) at the end'),
             ('rho_dev_mean_end', 'density: mean abs(rho / rho0 - 1) at the end'),
             ('rho_over_mean_end', 'density: mean compression at the end')],
}
ERROR_ROWS['obstacle'] = [('sensor_P1', 'P1 point (own coordinates)'),
                          ('t_end', 't at the end (s)')] + [
    ('%s_%s%s' % (sensor, key, suffix), '%s %s%s' % (sensor, name, label))
    for sensor in ('P1', 'P2', 'P3', 'P4')
    for key, name in (('arrival_s', 'arrival (s)'), ('peak_Pa', '5 ms peak (Pa)'),
                      ('mean_0.6_1.6_Pa', 'mean 0.6-1.6 s (Pa)'),
                      ('mean_1.6_4_Pa', 'mean 1.6-4.0 s (Pa)'),
                      ('impulse_0_6_Pa_s', 'impulse 0-6 s (Pa s)'), ('noise_Pa', 'noise (Pa)'))
    for suffix, label in (('', ''), ('_experiment', ', experiment'), ('_rel_error', ' rel. error'))
] + [('probe_vs_face_pressure_Pa', 'warpsph: max |probe - face_pressure| at its snapshots (Pa)')]
ERROR_ROWS['db3d'] = [('a', 'a (column length along x)'), ('n2', 'n^2 = H / a')] + \
    ERROR_ROWS['db2d'] + [('MM_note', 'note')]


def _group(recs):
    g = {}
    for r in recs:
        if r.get('warm'):
            continue
        g.setdefault((r['case'], r['label'], r['threads']), []).append(r)
    return g


def _tim(rs, key):
    ok = [r[key] for r in rs if r['rc'] == 0]
    if not ok:
        return None, '-'
    return min(ok), '%s [%s]' % (fmt(min(ok)), ', '.join(fmt(x) for x in ok))


def write_report(work, out, py, spy=None):
    with open(os.path.join(work, 'runs.jsonl')) as f:
        recs = [json.loads(line) for line in f if line.strip()]
    g = _group(recs)
    quick = any(r.get('quick') for r in recs)
    m = machine(py, spy)
    splash = any(r.get('code') == 'splash' for r in recs)
    try:
        with open(os.path.join(work, 'commands.txt')) as f:
            commands = f.read().strip().splitlines()
    except OSError:
        commands = []
    L = ['# Peer benchmark: PySPH 1.0b2%s against warpsph' % (
        ' and SPlisHSPlasH 2.19' if splash else ''), '']
    if quick:
        L += ['**Quick mode (shortened t_end): a check of the harness, not a benchmark.**', '']
    dates = sorted(r['start'] for r in recs if not r.get('warm'))
    L += ['Written by `benchmarks/peers.py` from `%s` (%d runs, %s to %s). Commands:' % (
        os.path.relpath(os.path.join(work, 'runs.jsonl'), ROOT), len(dates),
        dates[0] if dates else '-', dates[-1] if dates else '-'), '']
    L += ['    ' + c for c in commands] + ['']
    ran = [c for c in ORDER if any(k[0] == c for k in g)]
    reps = {c: max(len(v) for k, v in g.items() if k[0] == c) for c in ran}
    timed = [r for r in recs if not r.get('warm')]
    L += ['Cases run: %s. Not run: %s.' % (
        ', '.join('%s (%d repeat%s, threads %s)' % (
            c, reps[c], 's' if reps[c] > 1 else '', ','.join(str(t) for t in sorted(
                {k[2] for k in g if k[0] == c}))) for c in ran) or '-',
        ', '.join(c for c in ORDER if c not in ran) or 'none'), '']
    if timed:
        fc = [r['foreign_cores'] for r in timed]
        la = [r['loadavg_before'] for r in timed]
        L += ['Machine load during the timed runs: foreign cores (CPU of other processes) %s '
              'mean, %s to %s; 1-minute load average %s to %s.' % (
                  fmt(sum(fc) / len(fc), 2), fmt(min(fc), 2), fmt(max(fc), 2),
                  fmt(min(la), 2), fmt(max(la), 2)), '']
    ws, ps = m['warpsph_side'], m['pysph_side']
    L += ['Machine: %s, %d cores, Linux %s, %s. warpsph side: Python %s, warp-lang %s, '
          'NumPy %s. PySPH side: Python %s, PySPH %s, Cython %s, compyle %s, cyarray %s, '
          'NumPy %s.' % (m['cpu'], m['cores'], m['kernel'], m['gcc'], ws.get('python'),
                         ws.get('warp-lang'), ws.get('numpy'), ps.get('python'),
                         ps.get('pysph'), ps.get('Cython'), ps.get('compyle'),
                         ps.get('cyarray'), ps.get('numpy'))]
    if splash:
        ss = m['splash_side']
        L[-1] += (' SPlisHSPlasH side: Python %s, pysplishsplash %s (manylinux wheel, single '
                  'precision, OpenMP), NumPy %s%s.' % (
                      ss.get('python'), ss.get('pysplishsplash'), ss.get('numpy'),
                      ', LD_PRELOAD=' + GLDISPATCH if any(
                          (r.get('env') or {}).get('LD_PRELOAD') for r in recs
                          if r.get('code') == 'splash') else ''))
    L.append('')
    L += ['Times: process CPU time (user + sys of all threads, getrusage of the child) and '
          'wall time of the whole process (set-up and output included, compilation excluded '
          'by a warm-up run), min over the repeats [every repeat]; the jobs of a case ran '
          'alternately. "loop": the code\'s own time loop (PySPH "Run took", warpsph '
          'stepping_time_s%s). Ratios: PySPH / warpsph of the minima (above 1: warpsph is '
          'faster)%s. "foreign cores": CPU used by other processes during the run, in cores '
          '(the machine has %d). Errors: `benchmarks/peer_metrics.py`, the same code for '
          '%s, from the 1-thread repeat 0.' % (
              ', SPlisHSPlasH its steps 2 ... N measured inside the process' if splash else '',
              '; SPlisHSPlasH / warpsph likewise, against the case\'s first warpsph job'
              if splash else '', m['cores'], 'every code' if splash else 'both'), '']
    L += ['The 2 cores were shared with other work during these runs (the "foreign cores" '
          'of every run are listed). A 2-thread job needs both cores: with about one core '
          'busy elsewhere its threads wait for each other at every synchronisation, which '
          'costs PySPH\'s OpenMP build (spinning threads, many parallel regions per step) '
          'far more than its serial build (see the omp case where it ran); the minimum over '
          'the repeats is the least disturbed run, and the 2-thread figures measure the '
          'machine as much as the codes. The 1-thread CPU times are the robust comparison.',
          '']
    # summary
    L += ['## Summary', '',
          '| case | threads | PySPH CPU s | warpsph CPU s | CPU ratio | PySPH wall s | '
          'warpsph wall s | wall ratio | foreign cores, min..max (P / w) |', '|---' * 9 + '|']
    n_head = len(L)
    for case in ORDER:
        if not any(k[0] == case for k in g):
            continue
        labels = [lab for lab, _ in CASES[case][2]]
        if [j['code'] for _, j in CASES[case][2][:2]] != ['pysph', 'warpsph']:
            continue
        p_lab = labels[0]
        w_lab = labels[1]
        if not any(k[0] == case and k[1] == p_lab for k in g):
            continue  # PySPH not run here (--codes)
        for thr in sorted({k[2] for k in g if k[0] == case}):
            P_, W_ = g.get((case, p_lab, thr), []), g.get((case, w_lab, thr), [])
            pc, _ = _tim(P_, 'cpu')
            wc, _ = _tim(W_, 'cpu')
            pw, _ = _tim(P_, 'wall')
            ww, _ = _tim(W_, 'wall')
            L.append('| %s (%s) | %d | %s | %s | %s | %s | %s | %s | %s / %s |' % (
                case, w_lab, thr, fmt(pc), fmt(wc), _ratio(pc, wc), fmt(pw), fmt(ww),
                _ratio(pw, ww), _foreign_range(P_), _foreign_range(W_)))
    if splash:
        if len(L) == n_head:  # no PySPH row: no PySPH table
            del L[-2:]
        else:
            L.append('')
        L += splash_summary(g)
    L.append('')
    for case in ORDER:
        if not any(k[0] == case for k in g):
            continue
        metric, desc, jobs = CASES[case]
        labels = [lab for lab, _ in jobs if any(k[0] == case and k[1] == lab for k in g)]
        thrs = sorted({k[2] for k in g if k[0] == case})
        L += ['## %s: %s' % (case, desc), '']
        L += ['| | ' + ' | '.join(labels) + ' |', '|---|' + '---|' * len(labels)]
        first = {lab: next((r for t in thrs for r in g.get((case, lab, t), [])
                            if r['rc'] == 0), None) for lab in labels}
        row = lambda name, f: L.append('| %s | ' % name + ' | '.join(f(lab) for lab in labels)
                                       + ' |')
        jobd = dict(jobs)
        row('set-up', lambda lab: '`%s`' % ((jobd[lab].get('args') or jobd[lab].get('sets')
                                              or '(example defaults)') + _outputs(jobd[lab])) +
            ('' if jobd[lab]['code'] == 'pysph' else ' %s' % jobd[lab]['precision']))
        row('particles', lambda lab: _particles(first[lab]))
        row('steps', lambda lab: fmt(_steps(first[lab])))
        if case in ('blas', 'omp'):
            row('OMP_NUM_THREADS / OPENBLAS_NUM_THREADS / OMP_WAIT_POLICY',
                lambda lab: ' / '.join(str((first[lab] or {}).get('env', {}).get(k)) for k in (
                    'OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'OMP_WAIT_POLICY')))
        for thr in thrs:
            row('CPU us per particle-step, %d thr.' % thr, lambda lab: _per_ps(
                first[lab], _tim(g.get((case, lab, thr), []), 'cpu')[0]))
        p_lab = labels[0] if jobd[labels[0]]['code'] == 'pysph' else None
        # SPlisHSPlasH's ratios: this / the case's warpsph job (as PySPH / warpsph above)
        has_splash = any(jobd[lab]['code'] == 'splash' for lab in labels)
        w_lab = _reference(case) if has_splash else None
        w_lab = w_lab if w_lab in labels else None
        if has_splash:
            row('mean dt; iterations a step (pressure / divergence)', lambda lab: (
                '%s; %s / %s' % (fmt(first[lab].get('dt_mean')),
                                 fmt(first[lab].get('iterations_mean')),
                                 fmt(first[lab].get('divergence_iterations_mean')))
                if first[lab] and jobd[lab]['code'] == 'splash' else '-'))
        for thr in thrs:
            for key, name in (('cpu', 'CPU s'), ('wall', 'wall s')):
                row('%s, %d thread%s' % (name, thr, 's' if thr > 1 else ''),
                    lambda lab: _tim(g.get((case, lab, thr), []), key)[1])
                if p_lab:
                    pv, _ = _tim(g.get((case, p_lab, thr), []), key)
                    row('%s ratio PySPH / this, %d thr.' % (name.split()[0], thr),
                        lambda lab: fmt(pv / _tim(g.get((case, lab, thr), []), key)[0], 2)
                        if pv and _tim(g.get((case, lab, thr), []), key)[0] else '-')
                if w_lab:
                    wv, _ = _tim(g.get((case, w_lab, thr), []), key)
                    row('%s ratio this / %s, %d thr.' % (name.split()[0], w_lab, thr),
                        lambda lab: fmt(_tim(g.get((case, lab, thr), []), key)[0] / wv, 2)
                        if wv and _tim(g.get((case, lab, thr), []), key)[0] else '-')
            row('loop s, %d thr.' % thr, lambda lab: fmt(_tim(g.get((case, lab, thr), []),
                                                              'loop_s')[0]))
            row('foreign cores, %d thr.' % thr, lambda lab: ', '.join(
                fmt(r['foreign_cores'], 2) for r in g.get((case, lab, thr), [])) or '-')
            row('loadavg before, %d thr.' % thr, lambda lab: ', '.join(
                fmt(r['loadavg_before'], 2) for r in g.get((case, lab, thr), [])) or '-')
            row('busy threads (CPU s), %d thr.' % thr, lambda lab: _busy(
                g.get((case, lab, thr), [])))
        for key, name in ERROR_ROWS[metric]:
            row(name, lambda lab: fmt(((first[lab] or {}).get('errors') or {}).get(key)))
        bad = {lab: (first[lab] or {}).get('errors', {}).get('metric_error') for lab in labels}
        if any(bad.values()):
            row('metric error', lambda lab: str(bad[lab] or ''))
        L += ['', NOTES[case]]
        if case == 'obstacle':
            fig = obstacle_figure(case, labels, first, os.path.dirname(os.path.abspath(out)))
            if fig:
                L += ['', '![P1 and P3 against T](%s)' % os.path.basename(fig)]
        failed = [r for t in thrs for lab in labels for r in g.get((case, lab, t), [])
                  if r['rc'] != 0]
        L.append('')
        for r in failed:
            L.append('Failed: %s, %d threads, repeat %d, exit %d (`%s.log`).' % (
                r['label'], r['threads'], r['rep'], r['rc'], r['outdir']))
        if failed:
            L.append('')
    with open(out, 'w') as f:
        f.write('\n'.join(L) + '\n')


def _ratio(a, b):
    """a / b to 2 digits, '-' where either is missing."""
    return fmt(a / b, 2) if a and b else '-'


def _foreign_range(rs):
    """'min..max' of the runs' foreign cores, '-' for none."""
    return '..'.join(fmt(f(r['foreign_cores'] for r in rs), 2) for f in (min, max)) if rs else '-'


def _reference(case):
    """The label of the warpsph job the peers of ``case`` are compared with (its first)."""
    return next((lab for lab, job in CASES[case][2] if job['code'] == 'warpsph'), None)


def splash_summary(g):
    """The summary table of every SPlisHSPlasH job against its case's warpsph job."""
    L = ['| case | threads | SPlisHSPlasH job | steps | its CPU s | warpsph CPU s | CPU ratio | '
         'its wall s | warpsph wall s | wall ratio | front rms as run / aligned (warpsph) | '
         'foreign cores, min..max (S / w) |', '|---' * 12 + '|']

    def front(rs):
        e = next(((r.get('errors') or {}) for r in rs if r['rc'] == 0), {})
        return '%s / %s' % (fmt(e.get('MM_rms')), fmt(e.get('MM_rms_aligned')))
    for case in ORDER:
        w_lab = _reference(case)
        for lab, job in CASES[case][2]:
            if job['code'] != 'splash' or not any(k[:2] == (case, lab) for k in g):
                continue
            for thr in sorted({k[2] for k in g if k[:2] == (case, lab)}):
                S_, W_ = g.get((case, lab, thr), []), g.get((case, w_lab, thr), [])
                sc, wc = _tim(S_, 'cpu')[0], _tim(W_, 'cpu')[0]
                sw, ww = _tim(S_, 'wall')[0], _tim(W_, 'wall')[0]
                steps = next((r.get('steps') for r in S_ if r['rc'] == 0), None)
                L.append('| %s (%s) | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s (%s) | '
                         '%s / %s |' % (case, w_lab, thr, lab, fmt(steps), fmt(sc), fmt(wc),
                                        _ratio(sc, wc), fmt(sw), fmt(ww), _ratio(sw, ww),
                                        front(S_), front(W_), _foreign_range(S_),
                                        _foreign_range(W_)))
    return L


def _outputs(job):
    """' --pfreq N' / ' --outputs N' where a job sets its outputs (the obstacle case)."""
    if 'pfreq' in job:
        return ' --pfreq %d' % job['pfreq']
    return ' --outputs %d' % job['outputs'] if 'outputs' in job else ''


def obstacle_figure(case, labels, first, folder):
    """peers_obstacle.png: P1-P4 against t of every job (recorded every step) and the
    experiment's raw series; None without matplotlib or data."""
    try:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        sys.path.insert(0, HERE)
        import peer_metrics
        from warpsph.exact.experiments import kleefsman_raw
    except ImportError:
        return None
    fig, axes = plt.subplots(4, 1, figsize=(10, 11), sharex=True)
    colours = {'pysph': 'tab:green', 'warpsph': 'tab:blue'}
    drawn = False
    for ax, name in zip(axes, peer_metrics.FACE_SENSORS):
        t_ref, p_ref = kleefsman_raw(name)
        ax.plot(t_ref, p_ref, '-', color='tab:red', lw=0.8, label='Kleefsman et al. (2005), raw')
        for lab in labels:
            rec = first[lab]
            if not rec:
                continue
            try:
                t, series = peer_metrics.sensor_series(rec['code'], os.path.join(ROOT, rec['outdir']))
            except OSError:
                continue
            ax.plot(t, series[name], '-', color=colours.get(rec['code'], 'k'), lw=0.6,
                    label='%s, every step' % lab)
            drawn = True
        ax.set_ylabel('%s, z = %g m: p (Pa)' % (name, peer_metrics.FACE_SENSORS[name]))
        ax.set_ylim(-4000, 15000)
        ax.legend(loc='upper right', fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].set_title('%s: dam break onto a box, dx 0.04 m' % case)
    axes[-1].set_xlabel('t (s)')
    axes[-1].set_xlim(0, 6)
    path = os.path.join(folder, 'peers_%s.png' % case)
    if drawn:
        fig.savefig(path, dpi=100, bbox_inches='tight')
    plt.close(fig)
    return path if drawn else None


def _particles(rec):
    """'fluid N, wall M' of a run's initial state (PySPH: its arrays; SPlisHSPlasH: its
    fluid, the walls a volume map)."""
    if not rec:
        return '-'
    run = os.path.join(ROOT, rec['outdir'])
    try:
        if rec['code'] in ('pysph', 'splash'):
            import numpy as np
            d = np.load(os.path.join(run, 'plain_initial.npz'))
            return ', '.join('%s %d' % (k[:-2], len(d[k])) for k in d.files if k.endswith('_x'))
        import glob
        import h5py
        first = sorted(glob.glob(os.path.join(run, 'snapshots', 'snapshot_*.h5')))[0]
        with h5py.File(first, 'r') as f:
            n = [int(x) for x in f['Header'].attrs['NumPart_Total']]
        return ', '.join('%s %d' % (name, k) for name, k in zip(('fluid', 'wall'), n) if k)
    except (OSError, IndexError, KeyError):
        return fmt(rec.get('n_particles'))


def _n_total(rec):
    text = _particles(rec)
    try:
        return sum(int(part.split()[-1]) for part in text.split(','))
    except ValueError:
        return None


def _per_ps(rec, cpu):
    n, steps = _n_total(rec), _steps(rec)
    return fmt(1e6 * cpu / (n * steps)) if cpu and n and steps else '-'


def _steps(rec):
    if not rec:
        return None
    if rec.get('steps') is not None:
        return rec['steps']
    return (rec.get('errors') or {}).get('steps')


def _busy(rs):
    if not rs:
        return '-'
    r = rs[0]
    return '%d of %d: %s' % (len(r['busy_threads']), r['n_threads_seen'], ', '.join(
        '%s %s' % (n, fmt(c)) for n, c in r['busy_threads']))


def cmd_report(o):
    work = o.work or os.path.join(ROOT, 'runs', 'peers')
    if not os.path.exists(os.path.join(work, 'runs.jsonl')):
        fail('no %s: run "peers.py run" first' % os.path.join(work, 'runs.jsonl'))
    write_report(work, o.out or os.path.join(HERE, 'PEERS.md'),
                 peer_python('pysph', o.pysph_venv, False),
                 peer_python('splash', o.splash_venv, False))


def main(argv=None):
    ap = argparse.ArgumentParser(prog='peers.py', description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog='cases: ' + ', '.join(
                                     '%s (%s)' % (c, CASES[c][1]) for c in ORDER))
    sub = ap.add_subparsers(dest='command', required=True)
    s = sub.add_parser('setup', help='create the PySPH 1.0b2 and SPlisHSPlasH 2.19 venvs')
    s.add_argument('--pysph-venv', default=DEFAULT_VENV)
    s.add_argument('--splash-venv', default=DEFAULT_SPLASH_VENV)
    s.add_argument('--only', choices=('pysph', 'splash'), default=None,
                   help='set up only this peer')
    s.add_argument('--python', default=None, help='the python3 that creates the venvs')
    r = sub.add_parser('run', help='run the cases, write the report')
    r.add_argument('--cases', default='all', help='comma-separated, or all: ' + ', '.join(ORDER))
    r.add_argument('--codes', default='all', help='run only the jobs of these codes '
                   '(comma-separated, or all: %s)' % ', '.join(CODES))
    r.add_argument('--threads', default='1,2', help='thread counts, e.g. 1,2')
    r.add_argument('--repeat', type=int, default=2, help='timed runs of every job')
    r.add_argument('--quick', action='store_true', help='short t_end: checks the harness')
    r.add_argument('--no-warm', action='store_true', help='skip the untimed warm-up runs')
    r.add_argument('--work', default=None, help='outputs and runs.jsonl')
    r.add_argument('--out', default=None, help='the report (markdown)')
    r.add_argument('--pysph-venv', default=DEFAULT_VENV)
    r.add_argument('--splash-venv', default=DEFAULT_SPLASH_VENV)
    p = sub.add_parser('report', help='rewrite the report from WORK/runs.jsonl')
    p.add_argument('--work', default=None)
    p.add_argument('--out', default=None)
    p.add_argument('--pysph-venv', default=DEFAULT_VENV)
    p.add_argument('--splash-venv', default=DEFAULT_SPLASH_VENV)
    o = ap.parse_args(argv)
    {'setup': cmd_setup, 'run': cmd_run, 'report': cmd_report}[o.command](o)


if __name__ == '__main__':
    main()
