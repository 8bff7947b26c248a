"""One physics step's equilibrium of the massless object (:mod:`mvsim.sim.softobject`): the centre's
displacement that balances the contacts (p0, n, K, A, H), the substrate's Coulomb friction, a
medium's drag (:mod:`mvsim.sim.medium`) and the jaws' faces' friction.

The displacement minimises the step's convex incremental potential plus the friction's
dissipation: Newton along and across the net force, and where it stalls across a contact's knee
the exact solution of each set of contacts on their linear law. Internal units (uN, um).
"""

from __future__ import annotations

import math

from mvsim.sim.bodies import carried

_NEWTON_STEPS = 30  # the 2D solve converges in a few; a bound, not a tolerance knob
_TOLERANCE = 1e-12  # internal force (uN): the 2D solve's residual, round-off level against uN forces
_ACCEPT = 1e-9  # relative residual that accepts Newton's answer; beyond it the exact active-set solve decides


def _potential(p: float, K: float, A: float, H: float) -> float:
    """The contact's incremental energy at penetration ``p``; its derivative is max(K p + A, -H)."""
    knee = (-H - A) / K
    if p >= knee:
        return 0.5 * K * (p * p - knee * knee) + A * (p - knee) - H * knee
    return -H * p


class Equilibrium:
    """One step's equilibrium: contacts (p0, n, K, A, H) and the centre's displacement that balances them.

    ``drag`` (c, fx, fy), a medium's pull (:mod:`mvsim.sim.medium`): the force (fx, fy) - c d on
    an object that moves by d over the step (None: no medium moves it)."""

    def __init__(self, terms: list[tuple[float, float, float, float, float, float]], friction: float, drag: tuple[float, float, float] | None = None):
        self.terms = terms  # (p0, nx, ny, K, A, H) per contact
        self.friction = friction
        self.drag = drag

    def force(self, dx: float, dy: float) -> tuple[float, float, float, float, float]:
        """Net contact force on the object after it moves by (dx, dy), and its stiffness (xx, xy, yy)."""
        fx = fy = hxx = hxy = hyy = 0.0
        for p0, nx, ny, K, A, H in self.terms:
            p = p0 - nx * dx - ny * dy
            f = K * p + A
            if f > -H:
                hxx += K * nx * nx
                hxy += K * nx * ny
                hyy += K * ny * ny
            else:
                f = -H
            fx += f * nx
            fy += f * ny
        if self.drag is not None:
            c, ex, ey = self.drag
            fx, fy, hxx, hyy = fx + ex - c * dx, fy + ey - c * dy, hxx + c, hyy + c
        return fx, fy, hxx, hxy, hyy

    def objective(self, dx: float, dy: float) -> float:
        e = sum(_potential(p0 - nx * dx - ny * dy, K, A, H) for p0, nx, ny, K, A, H in self.terms)
        if self.drag is not None:
            c, ex, ey = self.drag
            e += 0.5 * c * (dx * dx + dy * dy) - ex * dx - ey * dy
        return e + self.friction * math.hypot(dx, dy)

    def solve(self) -> tuple[float, float]:
        """The centre's displacement (internal): 0 while friction holds, else where the net force equals it."""
        fx, fy, *_ = self.force(0.0, 0.0)
        norm = math.hypot(fx, fy)
        if norm <= self.friction:
            return 0.0, 0.0
        dx, dy = self._newton(fx / norm, fy / norm, norm)
        if self.residual(dx, dy) <= _ACCEPT * max(1.0, norm):
            return dx, dy
        # Newton stalled across a contact's knee (little curvature but the friction's across the net
        # force): solve each set of contacts on their linear law exactly and keep the consistent one.
        return self._active_sets(norm)

    def residual(self, dx: float, dy: float) -> float:
        """|net contact force - the friction opposing the motion| at (dx, dy), uN (0 at the solution)."""
        fx, fy, *_ = self.force(dx, dy)
        r = math.hypot(dx, dy)
        if r == 0.0:
            return max(0.0, math.hypot(fx, fy) - self.friction)
        return math.hypot(fx - self.friction * dx / r, fy - self.friction * dy / r)

    def _active_sets(self, norm: float) -> tuple[float, float]:
        """The exact solution: for each set S of contacts on their linear law (the others on their
        plateau), (M_S + lambda I) d = b_S with lambda |d| = friction, a monotone root in lambda."""
        best, best_res = (0.0, 0.0), math.inf
        n = len(self.terms)
        for mask in range(1 << n):
            mxx = mxy = myy = bx = by = 0.0
            for i, (p0, nx, ny, K, A, H) in enumerate(self.terms):
                if mask >> i & 1:
                    f0 = K * p0 + A
                    mxx += K * nx * nx
                    mxy += K * nx * ny
                    myy += K * ny * ny
                else:
                    f0 = -H
                bx += f0 * nx
                by += f0 * ny
            if self.drag is not None:
                c, ex, ey = self.drag
                mxx, myy, bx, by = mxx + c, myy + c, bx + ex, by + ey
            d = _friction_root(mxx, mxy, myy, bx, by, self.friction, norm)
            if d is None:
                continue
            res = self.residual(*d)
            if res < best_res:
                best, best_res = d, res
        return best

    def _newton(self, ux: float, uy: float, norm: float) -> tuple[float, float]:
        """The exact minimiser along the net force, then Newton across it."""
        dx, dy = self._along(ux, uy)
        return self._refine(dx, dy, norm)

    def _refine(self, dx: float, dy: float, norm: float) -> tuple[float, float]:
        for _ in range(_NEWTON_STEPS):
            fx, fy, hxx, hxy, hyy = self.force(dx, dy)
            r = math.hypot(dx, dy)
            if r == 0.0:
                break
            sx, sy = dx / r, dy / r
            # The residual of d/dx (potential + friction |x|) and its Hessian.
            gx, gy = -fx + self.friction * sx, -fy + self.friction * sy
            if math.hypot(gx, gy) <= _TOLERANCE * max(1.0, norm):
                break
            c = self.friction / r
            axx, axy, ayy = hxx + c * (1.0 - sx * sx), hxy - c * sx * sy, hyy + c * (1.0 - sy * sy)
            det = axx * ayy - axy * axy
            if det <= 0.0:
                break
            stepx, stepy = -(ayy * gx - axy * gy) / det, -(axx * gy - axy * gx) / det
            # Backtracking keeps the (convex) objective decreasing across a contact's knee.
            e0, t = self.objective(dx, dy), 1.0
            while t > 1e-6 and self.objective(dx + t * stepx, dy + t * stepy) > e0:
                t *= 0.5
            if t <= 1e-6:
                break
            dx, dy = dx + t * stepx, dy + t * stepy
        return dx, dy


    def _along(self, ux: float, uy: float) -> tuple[float, float]:
        """The exact minimiser along the direction (ux, uy) of the net force: a piecewise-linear root."""
        lo, hi = 0.0, 1.0
        while self._slope(hi * ux, hi * uy, ux, uy) < 0.0:
            lo, hi = hi, 2.0 * hi
            if hi > 1e9:  # nothing resists: a modelling error, not a root to find
                raise FloatingPointError("the object's equilibrium has no bound")
        for _ in range(200):
            fx, fy, hxx, hxy, hyy = self.force(lo * ux, lo * uy)
            slope = self.friction - (fx * ux + fy * uy)
            curvature = hxx * ux * ux + 2.0 * hxy * ux * uy + hyy * uy * uy
            if curvature > 0.0:
                t = lo - slope / curvature
                if lo <= t <= hi and abs(self._slope(t * ux, t * uy, ux, uy)) <= _TOLERANCE * max(1.0, abs(slope)):
                    return t * ux, t * uy
            mid = 0.5 * (lo + hi)
            if self._slope(mid * ux, mid * uy, ux, uy) < 0.0:
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-15 * hi:
                break
        t = 0.5 * (lo + hi)
        return t * ux, t * uy

    def _slope(self, dx: float, dy: float, ux: float, uy: float) -> float:
        fx, fy, *_ = self.force(dx, dy)
        return self.friction - (fx * ux + fy * uy)


def _friction_root(mxx: float, mxy: float, myy: float, bx: float, by: float, friction: float, norm: float) -> tuple[float, float] | None:
    """d with (M + lambda I) d = b and lambda |d| = friction (lambda > 0), or None where there is none;
    lambda |d(lambda)| rises monotonically from its limit at 0 to |b|."""
    def d_of(lam: float) -> tuple[float, float]:
        axx, ayy = mxx + lam, myy + lam
        det = axx * ayy - mxy * mxy
        return (ayy * bx - mxy * by) / det, (axx * by - mxy * bx) / det

    def phi(lam: float) -> float:
        x, y = d_of(lam)
        return lam * math.hypot(x, y) - friction

    if math.hypot(bx, by) <= friction:
        return None
    if friction == 0.0:
        det = mxx * myy - mxy * mxy
        return d_of(0.0) if det > 1e-12 * max(1.0, (mxx + myy) ** 2) else None
    lo = 1e-12 * max(mxx + myy, friction, 1.0)
    if phi(lo) >= 0.0:
        return None  # a direction no contact of this set resists is pushed harder than friction: no equilibrium here
    hi = 4.0 * lo
    while phi(hi) < 0.0:
        lo, hi = hi, hi * 4.0
        if hi > 1e30:
            return None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if phi(mid) < 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-15 * hi:
            break
    return d_of(0.5 * (lo + hi))


def displacement(terms: list[tuple[float, float, float, float, float, float]], friction: float, drag: tuple[float, float, float] | None = None) -> tuple[float, float]:
    """The centre's displacement over a step (internal) for contacts ``terms`` (p0, nx, ny, K, A, H)
    and a medium's ``drag`` (:class:`Equilibrium`)."""
    fx = fy = 0.0
    for p, nx, ny, K, A, H in terms:
        f = K * p + A
        if f < -H:
            f = -H
        fx += f * nx
        fy += f * ny
    if drag is not None:
        fx, fy = fx + drag[1], fy + drag[2]
    if fx * fx + fy * fy <= friction * friction:
        return 0.0, 0.0  # static friction holds: the common case, answered without the solver
    return Equilibrium(terms, friction, drag).solve()


def held_displacement(terms: list[tuple[float, float, float, float, float, float]], friction: float, drag: tuple[float, float, float] | None,
                      tangent: tuple[float, float], shift: float, grip: float) -> tuple[float, float]:
    """The centre's displacement (internal) with Coulomb friction at the jaws' faces as well.

    The jaws' faces are parallel, along ``tangent`` (unit, world), and move along it by ``shift``
    over the step; pressed on the object with normal forces whose sum times the friction
    coefficient is ``grip`` (the limit, from the step's start: the friction limit lags the normal
    force by one step, which keeps the problem convex). Either the object sticks to the faces (it
    moves along the tangent with them, and the faces supply the tangential force the rest needs,
    up to ``grip``) or it slides along them against ``grip``. ``grip`` 0: :func:`displacement`."""
    free = displacement(terms, friction, drag)
    if grip <= 0.0:
        return free
    tx, ty = tangent
    nx, ny = -ty, tx
    if abs(free[0] * tx + free[1] * ty - shift) <= 1e-12 * max(1.0, abs(shift)):
        return free  # it moves with the faces without their friction
    eq = Equilibrium(terms, friction, drag)
    # Stuck: d = shift t + lam n, lam where the force across the faces balances (a monotone root).
    lam = _balance_across(eq, tx, ty, nx, ny, shift)
    dx, dy = shift * tx + lam * nx, shift * ty + lam * ny
    fx, fy, *_ = eq.force(dx, dy)
    r = math.hypot(dx, dy)
    along = fx * tx + fy * ty - (friction * (dx * tx + dy * ty) / r if r > 0.0 else 0.0)
    capacity = grip + (friction if r == 0.0 else 0.0)  # at rest the substrate's static friction helps
    if abs(along) <= capacity:
        return dx, dy
    # Sliding along the faces the way the rest pushes, the faces' friction against it.
    sign = 1.0 if along > 0.0 else -1.0
    c, ex, ey = drag if drag is not None else (0.0, 0.0, 0.0)
    slid = displacement(terms, friction, (c, ex - sign * grip * tx, ey - sign * grip * ty))
    if sign * (slid[0] * tx + slid[1] * ty - shift) < 0.0:
        return dx, dy  # the friction would reverse it: it stays stuck at the limit
    return slid


def _balance_across(eq: Equilibrium, tx: float, ty: float, nx: float, ny: float, shift: float) -> float:
    """lam where the net force across the faces (along n) on an object displaced shift t + lam n
    vanishes, the substrate's friction included: the derivative of a convex energy, by bisection."""
    def slope(lam: float) -> float:
        dx, dy = shift * tx + lam * nx, shift * ty + lam * ny
        fx, fy, *_ = eq.force(dx, dy)
        r = math.hypot(dx, dy)
        return -(fx * nx + fy * ny) + (eq.friction * lam / r if r > 0.0 else 0.0)

    lo, hi = -1.0, 1.0
    while slope(lo) > 0.0:
        lo *= 2.0
        if lo < -1e9:
            raise FloatingPointError("the held object's equilibrium has no bound")
    while slope(hi) < 0.0:
        hi *= 2.0
        if hi > 1e9:
            raise FloatingPointError("the held object's equilibrium has no bound")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if slope(mid) < 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-15 * max(1.0, abs(hi)):
            break
    return 0.5 * (lo + hi)


def face_grip(contacts: dict, stage_pose: tuple[float, float, float], before: tuple[float, float, float] | None,
              centre: tuple[float, float], coefficient: float) -> tuple[tuple[float, float], float, float] | None:
    """The jaws' faces' friction this step (for :func:`held_displacement`): their tangent (world), how far
    they moved along it at the object's centre, the limit (``coefficient`` x the jaws' normal forces at the
    step's start); None while no jaw presses. Internal units, poses (x, y, angle) of the stage."""
    pressing = sum(max(contacts[side].force, 0.0) for side in ("left", "right") if contacts[side].touching)
    if pressing <= 0.0:
        return None
    th = stage_pose[2]
    tangent = (math.cos(th), math.sin(th))
    ux, uy = carried(before, stage_pose, centre) if before is not None and before != stage_pose else (0.0, 0.0)
    return tangent, ux * tangent[0] + uy * tangent[1], coefficient * pressing


def turns_held(contacts: dict, coefficient: float, substrate_friction: float) -> bool:
    """Whether the jaws turning carry the held object's attitude along: both press on it and their
    faces' friction (``coefficient`` x their normal forces, at its rim) outweighs the substrate's
    (``substrate_friction``, taken at the rim too: a bound, the pivoting friction of a small patch is less)."""
    left, right = contacts["left"], contacts["right"]
    if not (left.touching and right.touching):
        return False
    return coefficient * (max(left.force, 0.0) + max(right.force, 0.0)) > substrate_friction
