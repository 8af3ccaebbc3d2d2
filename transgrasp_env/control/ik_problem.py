"""The arm IK's quadratic program over the moving joints only.

mink's `build_ik` assembles the QP over every DOF of the model (29 for the PR2) and the
solver then sees frozen joints as variables. The arm moves 7 or 8 of them; these pieces
build the same objective, the same joint limits and the same clearance rows as mink does,
restricted to those columns (tests compare them with mink's), and hand them to daqp.
"""

from __future__ import annotations

from ctypes import c_int

import daqp
import mink
import mujoco
import numpy as np
from numba import njit


def task_objective(configuration: mink.Configuration, tasks: list[mink.Task],
                   columns: np.ndarray, damping: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """(H, c) of mink's QP objective for `tasks`, over the DOFs `columns` only.

    mink stacks the tasks' cost-weighted Jacobians W and errors e into H = WᵀW + (damping +
    Σ LM terms)·I and c = −eᵀW; the block of the moving DOFs needs only W's columns of them.
    """
    residuals = [task.compute_qp_residual(configuration) for task in tasks]
    W = np.concatenate([jacobian.take(columns, axis=1) for jacobian, _, _ in residuals])
    H = W.T @ W
    H.flat[::len(columns) + 1] += damping + sum(lm for _, _, lm in residuals)
    return H, -(np.concatenate([error for _, error, _ in residuals]) @ W)


class JointBounds:
    """Per-step bounds on the displacement of 1-DOF joints: mink's ConfigurationLimit
    (gain·(q_max − q) and gain·(q − q_min)) and VelocityLimit (v_max·dt) as one box.

    The same constraints as those two limits' inequality rows, given to daqp as variable
    bounds: a smaller QP and no per-step matrix building.
    """

    def __init__(self, model: mujoco.MjModel, velocities: dict[str, float],
                 gain: float = 0.95) -> None:
        self.velocities = dict(velocities)  # joint name -> max speed (m/s or rad/s)
        self.dofs = np.array([model.joint(j).dofadr[0] for j in velocities])
        self._qadr = np.array([model.joint(j).qposadr[0] for j in velocities])
        limited = np.array([bool(model.joint(j).limited[0]) for j in velocities])
        ranges = np.array([model.joint(j).range for j in velocities])
        self._lower = np.where(limited, ranges[:, 0], -np.inf)
        self._upper = np.where(limited, ranges[:, 1], np.inf)
        self._speed = np.array(list(velocities.values()), dtype=float)
        self._gain = gain

    def at(self, q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) bounds on Δq of `self.dofs` at configuration `q`."""
        position = q[self._qadr]
        step = self._speed * dt
        lower = np.maximum(self._gain * (self._lower - position), -step)
        upper = np.minimum(self._gain * (self._upper - position), step)
        return lower, upper


class ClearanceRows:
    """The inequality rows of mink `CollisionAvoidanceLimit`s, over chosen DOF columns.

    Per geom pair nearer than its detection distance: the velocity damper
    n·(J₂ − J₁)Δq ≥ −(gain·(d − d_min)/dt + relaxation) of mink's limit, n the unit normal
    between the nearest points. A side fixed to the world has no Jacobian to compute; pairs
    beyond their detection distance give no row (mink's zero row with an infinite bound);
    pairs that bounding volumes show to be beyond it are not measured.
    """

    def __init__(self, model: mujoco.MjModel, limits: list[mink.CollisionAvoidanceLimit]
                 ) -> None:
        self._model = model
        pairs = [(g1, g2, limit) for limit in limits for g1, g2 in limit.geom_id_pairs]
        self._pairs = [(g1, g2, int(model.geom_bodyid[g1]), int(model.geom_bodyid[g2]),
                        model.body_weldid[model.geom_bodyid[g1]] == 0,
                        model.body_weldid[model.geom_bodyid[g2]] == 0,
                        limit.collision_detection_distance,
                        limit.minimum_distance_from_collisions, limit.gain,
                        limit.bound_relaxation) for g1, g2, limit in pairs]
        # a cheap lower bound on each distance skips far pairs (most of them, with object
        # obstacles): the smaller geom's bounding sphere against the other's bounding box
        small_first = [model.geom_rbound[g1] <= model.geom_rbound[g2] for g1, g2, _ in pairs]
        self._sphere = np.array([p[0] if s else p[1] for p, s in zip(pairs, small_first)], int)
        self._box = np.array([p[1] if s else p[0] for p, s in zip(pairs, small_first)], int)
        self._reach = np.array([limit.collision_detection_distance for *_, limit in pairs])
        self._fromto = np.empty(6)
        self._normal = np.empty(3)
        self._jac = np.empty((3, model.nv))
        self._jac2 = np.empty((3, model.nv))

    def __len__(self) -> int:
        return len(self._pairs)

    def at(self, data: mujoco.MjData, dt: float, columns: np.ndarray
           ) -> tuple[np.ndarray | None, np.ndarray | None]:
        """(G, h) with G·Δq ≤ h over `columns`, one row per pair in reach; (None, None) if
        no pair is."""
        model, fromto, normal, jac = self._model, self._fromto, self._normal, self._jac
        rows, bounds = [], []
        near = _pairs_in_reach(data.geom_xpos, data.geom_xmat, model.geom_rbound, model.geom_aabb,
                               self._sphere, self._box, self._reach)
        for index in near:
            (g1, g2, body1, body2, fixed1, fixed2, reach, keep, gain,
             relaxation) = self._pairs[index]
            distance = mujoco.mj_geomDistance(model, data, g1, g2, reach, fromto)
            if abs(distance - reach) < 1e-12:
                continue
            np.subtract(fromto[3:], fromto[:3], out=normal)
            mujoco.mju_normalize3(normal)
            if distance >= 0:  # the row is −n·(J₂ − J₁)
                normal *= -1.0
            if fixed1:
                mujoco.mj_jac(model, data, jac, None, fromto[3:], body2)
            else:
                mujoco.mj_jac(model, data, jac, None, fromto[:3], body1)
                jac *= -1.0
                if not fixed2:
                    mujoco.mj_jac(model, data, self._jac2, None, fromto[3:], body2)
                    jac += self._jac2
            rows.append(normal @ jac)
            bounds.append(gain * (distance - keep) / dt + relaxation if distance > keep
                          else relaxation)
        if not rows:
            return None, None
        return np.array(rows).take(columns, axis=1), np.array(bounds)


@njit(cache=True, nogil=True)
def _pairs_in_reach(xpos, xmat, rbound, aabb, sphere, box, reach):
    """Indices of the pairs whose sphere-to-box distance is under their reach (a lower
    bound on the geoms' distance: the sphere bounds one geom, the box, in its own frame,
    the other)."""
    near = np.empty(len(sphere), np.int64)
    count = 0
    for i in range(len(sphere)):
        s, b = sphere[i], box[i]
        squared = 0.0
        for axis in range(3):  # the sphere's centre in the box geom's frame, vs the box
            local = -aabb[b, axis]
            for k in range(3):
                local += xmat[b, 3 * k + axis] * (xpos[s, k] - xpos[b, k])
            outside = abs(local) - aabb[b, 3 + axis]
            if outside > 0:
                squared += outside * outside
        if np.sqrt(squared) - rbound[s] < reach[i]:
            near[count] = i
            count += 1
    return near[:count]


_C_INT = np.dtype(c_int)  # daqp's constraint-sense array; resolving ctypes costs ~2 µs a call


def solve_with_daqp(H: np.ndarray, f: np.ndarray, G: np.ndarray | None, h: np.ndarray | None,
                    lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """argmin ½xᵀHx + fᵀx s.t. Gx ≤ h, lower ≤ x ≤ upper, by daqp (bounds first, as daqp
    takes them; what qpsolvers.solve_qp(..., solver="daqp") builds, without its overhead)."""
    rows = 0 if G is None else G.shape[0]
    upper_all = np.concatenate([upper, h]) if rows else upper
    lower_all = np.concatenate([lower, np.full(rows, -1e30)]) if rows else lower
    A = G if rows else np.zeros((0, f.size))
    x, _, exitflag, _ = daqp.solve(H, f, A, upper_all, lower_all,
                                   np.zeros(f.size + rows, dtype=_C_INT))
    if exitflag <= 0:
        raise mink.NoSolutionFound(f"daqp (exit flag {exitflag})")
    return x
