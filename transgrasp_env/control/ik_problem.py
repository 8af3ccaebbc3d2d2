"""The arm IK's quadratic program over the moving joints only.

mink's `build_ik` assembles the QP over every DOF of the model (29 for the PR2) and the
solver then sees frozen joints as variables. The arm moves 7 or 8 of them; these pieces
build the same objective, the same joint limits and the same clearance rows as mink does,
restricted to those columns (tests compare them with mink's), and solve it: daqp, or a
compiled active-set solver for the common box-only case. A control step runs the IK once,
so per-call overhead matters as much as arithmetic: the objective, the bounds and the box
solver are numba-compiled passes.
"""

from __future__ import annotations

from ctypes import c_int

import daqp
import mink
import mujoco
import numpy as np
from numba import njit


class FrameAndPostureObjective:
    """(H, c) of mink's QP objective for a site `FrameTask` and a `PostureTask`, over the
    DOF columns that move, in one compiled pass.

    mink stacks the tasks' cost-weighted Jacobians W and errors e into H = WᵀW + (damping +
    Σ LM terms)·I and c = −eᵀW; the block of the moving DOFs needs only W's columns of them.
    The frame task's error is the body twist log(T_frame⁻¹·T_target) and its Jacobian
    −jlog(T_target⁻¹·T_frame)·J_body, as in mink (same closed forms, same small-angle
    branch); the posture task's Jacobian is the identity. Costs, gains, LM damping and the
    posture target are read from the mink tasks at each call. 1-DOF joints only.
    """

    def __init__(self, model: mujoco.MjModel, frame_task: mink.FrameTask,
                 posture_task: mink.PostureTask, damping: float = 1e-12) -> None:
        if frame_task.frame_type != "site":
            raise ValueError(f"the frame task must track a site, got a {frame_task.frame_type}")
        one_dof = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
        if not all(int(t) in one_dof for t in model.jnt_type):
            raise ValueError("FrameAndPostureObjective handles hinge and slide joints only")
        self.frame_task, self.posture_task, self.damping = frame_task, posture_task, damping
        self._site = model.site(frame_task.frame_name).id
        self._dof_qpos = model.jnt_qposadr[model.dof_jntid].astype(np.int64)
        self._jacp = np.empty((3, model.nv))
        self._jacr = np.empty((3, model.nv))

    def at(self, model: mujoco.MjModel, data: mujoco.MjData, target: np.ndarray,
           columns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(H, c) over `columns` at the kinematics in `data`, the frame toward `target` (4×4)."""
        frame, posture = self.frame_task, self.posture_task
        if posture.target_q is None:
            raise mink.TargetNotSet("PostureTask")
        mujoco.mj_jacSite(model, data, self._jacp, self._jacr, self._site)
        return _frame_and_posture(
            data.site_xpos[self._site], data.site_xmat[self._site], target, self._jacp,
            self._jacr, data.qpos, posture.target_q, self._dof_qpos, columns, frame.cost,
            float(frame.gain), float(frame.lm_damping), posture.cost, float(posture.gain),
            float(posture.lm_damping), self.damping)


_SMALL = 1e-10  # mink's threshold on θ (rotation log) and θ² (SE3 log and jlog)


@njit(cache=True, nogil=True)
def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@njit(cache=True, nogil=True)
def _mul3(a, b):
    out = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                out[i, j] += a[i, k] * b[k, j]
    return out


@njit(cache=True, nogil=True)
def _rotation_log(R):
    """Rotation vector of R, through its unit quaternion (w ≥ 0)."""
    trace = R[0, 0] + R[1, 1] + R[2, 2]
    if trace > 0.0:
        w = 0.5 * np.sqrt(1.0 + trace)
        x, y, z = (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), \
            (R[1, 0] - R[0, 1]) / (4 * w)
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        x = 0.5 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        w, y, z = (R[2, 1] - R[1, 2]) / (4 * x), (R[0, 1] + R[1, 0]) / (4 * x), \
            (R[0, 2] + R[2, 0]) / (4 * x)
    elif R[1, 1] > R[2, 2]:
        y = 0.5 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        w, x, z = (R[0, 2] - R[2, 0]) / (4 * y), (R[0, 1] + R[1, 0]) / (4 * y), \
            (R[1, 2] + R[2, 1]) / (4 * y)
    else:
        z = 0.5 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        w, x, y = (R[1, 0] - R[0, 1]) / (4 * z), (R[0, 2] + R[2, 0]) / (4 * z), \
            (R[1, 2] + R[2, 1]) / (4 * z)
    norm = np.sqrt(w * w + x * x + y * y + z * z)
    if w < 0.0:
        norm = -norm
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    vector_norm = np.sqrt(x * x + y * y + z * z)
    if vector_norm < _SMALL:
        return np.zeros(3)
    scale = 2.0 * np.arctan2(vector_norm, w) / vector_norm
    return np.array([scale * x, scale * y, scale * z])


@njit(cache=True, nogil=True)
def _se3_jlog_inverse_error(rho, omega, theta2):
    """mink's jlog(T⁻¹) for T = exp((ρ, ω)): the left Jacobian inverse of SE(3) at (ρ, ω)."""
    out = np.eye(6)
    if theta2 < _SMALL:
        return out
    theta = np.sqrt(theta2)
    sin, cos = np.sin(theta), np.cos(theta)
    W, V = _skew(omega), _skew(rho)
    WW = _mul3(W, W)
    beta = (1.0 - theta * sin / (2.0 * (1.0 - cos))) / theta2
    L = np.eye(3) - 0.5 * W + beta * WW
    theta4 = theta2 * theta2
    b = (theta - sin) / (theta2 * theta)
    c = (1.0 - 0.5 * theta2 - cos) / theta4
    d = (2.0 * theta - 3.0 * sin + theta * cos) / (2.0 * theta4 * theta)
    VW = _mul3(V, W)
    WV = VW.T.copy()
    WVW = _mul3(WV, W)
    VWW = _mul3(VW, W)
    Q = 0.5 * V + b * (WV + VW + WVW) - c * (VWW - VWW.T - 3.0 * WVW) \
        + d * (_mul3(WVW, W) + _mul3(W, WVW))
    LQL = _mul3(_mul3(L, Q), L)
    out[:3, :3] = L
    out[3:, 3:] = L
    out[:3, 3:] = -LQL
    return out


@njit(cache=True, nogil=True)
def _frame_and_posture(site_pos, site_mat, target, jacp, jacr, q, q_posture, dof_qpos, columns,
                       frame_cost, frame_gain, frame_lm, posture_cost, posture_gain, posture_lm,
                       damping):
    R = site_mat.reshape(3, 3)
    # the frame task: body twist e = log(T_b⁻¹ T_t) = (ρ, ω)
    R_bt = np.zeros((3, 3))
    p_bt = np.zeros(3)
    for i in range(3):
        for j in range(3):
            for k in range(3):
                R_bt[i, j] += R[k, i] * target[k, j]
            p_bt[i] += R[j, i] * (target[j, 3] - site_pos[j])
    omega = _rotation_log(R_bt)
    theta2 = omega[0] * omega[0] + omega[1] * omega[1] + omega[2] * omega[2]
    W = _skew(omega)
    if theta2 < _SMALL:
        v_inverse = np.eye(3) - 0.5 * W + _mul3(W, W) / 12.0
    else:
        theta = np.sqrt(theta2)
        half = 0.5 * theta
        v_inverse = np.eye(3) - 0.5 * W \
            + (1.0 - 0.5 * theta * np.cos(half) / np.sin(half)) / theta2 * _mul3(W, W)
    rho = np.zeros(3)
    for i in range(3):
        for j in range(3):
            rho[i] += v_inverse[i, j] * p_bt[j]
    jlog = _se3_jlog_inverse_error(rho, omega, theta2)
    n = len(columns)
    body = np.empty((6, n))  # the frame's body Jacobian over the columns
    for col in range(n):
        dof = columns[col]
        for i in range(3):
            body[i, col] = R[0, i] * jacp[0, dof] + R[1, i] * jacp[1, dof] + R[2, i] * jacp[2, dof]
            body[3 + i, col] = R[0, i] * jacr[0, dof] + R[1, i] * jacr[1, dof] \
                + R[2, i] * jacr[2, dof]
    error = np.empty(6)
    error[:3], error[3:] = rho, omega
    weighted = np.empty((6, n))
    weighted_error = np.empty(6)
    for r in range(6):
        weighted_error[r] = frame_cost[r] * (-frame_gain * error[r])
        for col in range(n):
            total = 0.0
            for k in range(6):
                total += jlog[r, k] * body[k, col]
            weighted[r, col] = -frame_cost[r] * total
    mu = frame_lm * np.sum(weighted_error * weighted_error)
    # the posture task: e = q − q*, Jacobian I
    posture_error = np.empty(len(dof_qpos))
    for dof in range(len(dof_qpos)):
        adr = dof_qpos[dof]
        posture_error[dof] = posture_cost[dof] * (-posture_gain * (q[adr] - q_posture[adr]))
    mu += posture_lm * np.sum(posture_error * posture_error)
    H = np.zeros((n, n))
    c = np.zeros(n)
    for i in range(n):
        for j in range(n):
            for r in range(6):
                H[i, j] += weighted[r, i] * weighted[r, j]
        for r in range(6):
            c[i] -= weighted_error[r] * weighted[r, i]
        dof = columns[i]
        H[i, i] += posture_cost[dof] * posture_cost[dof] + damping + mu
        c[i] -= posture_error[dof] * posture_cost[dof]
    return H, c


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
        self._all = np.arange(len(self.dofs))

    def at(self, q: np.ndarray, dt: float, pick: np.ndarray | None = None
           ) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) bounds on Δq of `self.dofs` (or of `self.dofs[pick]`) at
        configuration `q`."""
        if pick is None:
            pick = self._all
        return _box_bounds(q, self._qadr, self._lower, self._upper, self._speed, dt,
                           self._gain, pick)


@njit(cache=True, nogil=True)
def _box_bounds(q, qadr, lowest, highest, speed, dt, gain, pick):
    lower = np.empty(len(pick))
    upper = np.empty(len(pick))
    for i in range(len(pick)):
        j = pick[i]
        position = q[qadr[j]]
        lower[i] = max(gain * (lowest[j] - position), -speed[j] * dt)
        upper[i] = min(gain * (highest[j] - position), speed[j] * dt)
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


def solve_qp(H: np.ndarray, f: np.ndarray, G: np.ndarray | None, h: np.ndarray | None,
             lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """argmin ½xᵀHx + fᵀx s.t. Gx ≤ h, lower ≤ x ≤ upper (H positive definite).

    Most control steps have no clearance row in reach, only the joint bounds: those boxes
    go to a compiled active-set solver (`box_qp`, exact bounds); the rest, and any box
    that solver gives up on, to daqp."""
    if G is None:
        x, solved = box_qp(H, f, lower, upper)
        if solved:
            return x
    return solve_with_daqp(H, f, G, h, lower, upper)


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


@njit(cache=True, nogil=True)
def _free_minimiser(H, f, x, free):
    """x with its free entries replaced by the minimiser over them, the others held
    (Cholesky of H's free block)."""
    index = np.flatnonzero(free)
    k = len(index)
    L = np.zeros((k, k))
    rhs = np.empty(k)
    for a in range(k):
        i = index[a]
        total = -f[i]
        for j in range(len(x)):
            if not free[j]:
                total -= H[i, j] * x[j]
        rhs[a] = total
        for b in range(a + 1):
            value = H[i, index[b]]
            for c in range(b):
                value -= L[a, c] * L[b, c]
            if a == b:
                L[a, a] = np.sqrt(value)
            else:
                L[a, b] = value / L[b, b]
    for a in range(k):  # L y = rhs
        for c in range(a):
            rhs[a] -= L[a, c] * rhs[c]
        rhs[a] /= L[a, a]
    for a in range(k - 1, -1, -1):  # Lᵀ z = y
        for c in range(a + 1, k):
            rhs[a] -= L[c, a] * rhs[c]
        rhs[a] /= L[a, a]
    out = x.copy()
    for a in range(k):
        out[index[a]] = rhs[a]
    return out


@njit(cache=True, nogil=True)
def box_qp(H, f, lower, upper, max_iterations=100, multiplier_tolerance=1e-12):
    """(argmin ½xᵀHx + fᵀx s.t. lower ≤ x ≤ upper, True) for H positive definite, by a
    primal active-set method: bounds hold exactly, the KKT conditions to rounding.
    (undefined, False) if the box is empty or it does not converge."""
    n = len(f)
    x = np.empty(n)
    bound = np.zeros(n, np.int64)  # -1 held at lower, +1 held at upper, 0 free
    for i in range(n):
        if lower[i] > upper[i]:
            return x, False
        x[i] = min(max(0.0, lower[i]), upper[i])
        if x[i] == lower[i] and lower[i] > 0.0:
            bound[i] = -1
        elif x[i] == upper[i] and upper[i] < 0.0:
            bound[i] = 1
    for _ in range(max_iterations):
        candidate = _free_minimiser(H, f, x, bound == 0)
        step, blocking = 1.0, -1
        for i in range(n):
            if bound[i] != 0:
                continue
            move = candidate[i] - x[i]
            if candidate[i] < lower[i] and (lower[i] - x[i]) / move < step:
                step, blocking = (lower[i] - x[i]) / move, i
            elif candidate[i] > upper[i] and (upper[i] - x[i]) / move < step:
                step, blocking = (upper[i] - x[i]) / move, i
        if blocking >= 0:  # walk to the first bound in the way and hold it there
            for i in range(n):
                if bound[i] == 0:
                    x[i] += step * (candidate[i] - x[i])
            if candidate[blocking] < lower[blocking]:
                x[blocking], bound[blocking] = lower[blocking], -1
            else:
                x[blocking], bound[blocking] = upper[blocking], 1
            continue
        x = candidate
        worst, release = -multiplier_tolerance, -1
        for i in range(n):  # held bounds must push outward: multiplier ≥ 0
            if bound[i] == 0:
                continue
            gradient = f[i]
            for j in range(n):
                gradient += H[i, j] * x[j]
            multiplier = gradient if bound[i] < 0 else -gradient
            if multiplier < worst:
                worst, release = multiplier, i
        if release < 0:
            return x, True
        bound[release] = 0
    return x, False
