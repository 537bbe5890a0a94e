"""Solid walls as geometry: the boxes a scene's walls fill (warpsph.geometry.Box), on the device.

Wall particles carry the walls' pressure (Adami, Hu & Adams 2012); the geometry says where the
solid is, exactly, and serves two things:

- the no-penetration condition: a fluid particle whose centre is closer to a solid's surface
  than the contact distance d_c and moving towards it loses that normal component of its
  velocity (for every solid in turn, so a concave corner holds on both faces). A kinematic
  condition, not a force: it removes m (v.n)^2 / 2 of kinetic energy, never adds any, and does
  no work on the motion along the wall. Fluid at rest stands half a spacing from a wall, where
  the walls' pressure holds it; the condition only acts on fluid that the pressure did not stop
  (a fast splash, or a sheet in tension pulled towards the wall's particles): the role of the
  no-penetration velocity correction of DualSPHysics' modified dynamic boundaries (its
  NoPenetration option beside the mDBC of English et al. 2022), here against the geometry's
  exact surfaces rather than the wall particles' normals;
- counting the fluid particles inside a solid (past its surface), every step.

Boxes are stored with three components, the unused ones unbounded.
"""

import functools

import warp as wp

from .common import module_name, vector_type

#: a bound for the unused axes of a 2-D box (finite: float32 arithmetic stays exact)
UNBOUNDED = 1.0e30


@wp.struct
class SolidBox:
    lower: wp.vec3d
    upper: wp.vec3d


def solid_boxes(boxes, device) -> tuple[wp.array, int]:
    """The device array of ``boxes`` (warpsph.geometry.Box; one placeholder where there are
    none) and their count."""
    rows = []
    for box in boxes:
        b = SolidBox()
        d = len(box.lower)
        b.lower = wp.vec3d(*box.lower, *([-UNBOUNDED] * (3 - d)))
        b.upper = wp.vec3d(*box.upper, *([UNBOUNDED] * (3 - d)))
        rows.append(b)
    count = len(rows)
    if not rows:
        rows = [SolidBox()]
    return wp.array(rows, dtype=SolidBox, device=device), count


@wp.struct
class Contact:
    distance: wp.float64  # from the box's surface: positive outside, negative inside
    normal: wp.vec3d  # out of the box, at its closest surface point


@wp.func
def box_contact(x: wp.vec3d, box: SolidBox) -> Contact:
    """The signed distance of x from the box's surface and the outward normal there: outside,
    from the closest point of the box; inside, from the nearest face."""
    c = Contact()
    closest = wp.vec3d(wp.clamp(x[0], box.lower[0], box.upper[0]),
                       wp.clamp(x[1], box.lower[1], box.upper[1]),
                       wp.clamp(x[2], box.lower[2], box.upper[2]))
    r = x - closest
    d = wp.length(r)
    if d > wp.float64(0.0):
        c.distance = d
        c.normal = r / d
        return c
    depth = wp.float64(UNBOUNDED)
    normal = wp.vec3d(0.0)
    for k in range(3):
        below = x[k] - box.lower[k]
        above = box.upper[k] - x[k]
        if below < depth:
            depth = below
            normal = wp.vec3d(0.0)
            normal[k] = wp.float64(-1.0)
        if above < depth:
            depth = above
            normal = wp.vec3d(0.0)
            normal[k] = wp.float64(1.0)
    c.distance = -depth
    c.normal = normal
    return c


@wp.func
def inside_any(x: wp.vec3d, boxes: wp.array(dtype=SolidBox), count: int) -> int:
    """1 if x lies strictly inside one of the boxes, else 0."""
    for k in range(count):
        b = boxes[k]
        if (x[0] > b.lower[0] and x[1] > b.lower[1] and x[2] > b.lower[2] and x[0] < b.upper[0]
                and x[1] < b.upper[1] and x[2] < b.upper[2]):
            return 1
    return 0


@functools.cache
def no_penetration_kernel(T, swept: bool = False, module: str | None = None):
    """Kernel over the fluid: v loses its component towards every box whose surface lies
    closer to x than ``contact`` (the module's docstring). ``swept``: that a drift of dt would
    bring closer than ``contact``, moving along the box's normal at x by the component of v
    towards it (a step of the incompressible solver moves the fastest particle 0.4 dx, further
    than the contact distance, and at an edge of a box the nearest face of a point past it may
    be the wrong one); the kernel then takes dt. ``module``:
    the Warp module to build it in (default the precision's)."""
    V = vector_type(T)
    module = module or module_name(T)

    @wp.func
    def differ(a: wp.vec3d, b: wp.vec3d) -> bool:
        return a[0] != b[0] or a[1] != b[1] or a[2] != b[2]

    @wp.func
    def strip(xi: wp.vec3d, vi: wp.vec3d, boxes: wp.array(dtype=SolidBox), count: int,
              contact: wp.float64, dt: wp.float64) -> wp.vec3d:
        """vi without its components towards the boxes it comes within ``contact`` of when
        moved by dt along each component (dt = 0: where it is now)."""
        reach = contact + dt * wp.length(vi)
        for k in range(count):
            box = boxes[k]
            # the squared distance to the box first: most particles are far from every solid
            r = xi - wp.vec3d(wp.clamp(xi[0], box.lower[0], box.upper[0]),
                              wp.clamp(xi[1], box.lower[1], box.upper[1]),
                              wp.clamp(xi[2], box.lower[2], box.upper[2]))
            if wp.dot(r, r) < reach * reach:
                c = box_contact(xi, box)
                towards = wp.dot(vi, c.normal)
                if c.distance + dt * towards < contact and towards < wp.float64(0.0):
                    vi = vi - c.normal * towards
        return vi

    if swept:
        @wp.kernel(module=module, enable_backward=False)
        def no_penetration_swept(offset: int, x: wp.array(dtype=V),
                                 boxes: wp.array(dtype=SolidBox), count: int,
                                 contact: wp.float64, v: wp.array(dtype=V),
                                 dt: wp.array(dtype=T)):
            i = wp.tid() + offset
            vi = wp.vec3d(v[i])
            stripped = strip(wp.vec3d(x[i]), vi, boxes, count, contact, wp.float64(dt[0]))
            if differ(stripped, vi):
                v[i] = V(stripped)

        return no_penetration_swept

    @wp.kernel(module=module, enable_backward=False)
    def no_penetration(offset: int, x: wp.array(dtype=V), boxes: wp.array(dtype=SolidBox),
                       count: int, contact: wp.float64, v: wp.array(dtype=V)):
        i = wp.tid() + offset
        vi = wp.vec3d(v[i])
        stripped = strip(wp.vec3d(x[i]), vi, boxes, count, contact, wp.float64(0.0))
        if differ(stripped, vi):
            v[i] = V(stripped)

    return no_penetration
