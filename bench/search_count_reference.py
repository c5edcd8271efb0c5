"""An independent count of the IK solutions of a 6R arm whose axes 2 and 3 are parallel and whose
axes 5 and 6 meet (bezga's 1-D search family, cpp/src/kinematics/ik_search.cpp), for cross-checking
that solver's solution sets.

bezga searches joint 1. This reference searches joint 4 instead, the decomposition IK-Geo gives
for two intersecting axes (Elias & Wen, arXiv 2211.05737, section on 1-D searches; with axes 2 and
3 parallel its subproblem 5 reduces to subproblems 4, 3 and 1), written here in NumPy from the
arm's joint lines at q = 0 (its product of exponentials), not from bezga's code:

- G_i is the rigid motion of joint i, E = F T(0)^-1 = G1 ... G6 for the flange pose F, and W0 the
  point where axes 5 and 6 meet, which G5 and G6 leave in place: W = E W0.
- Given theta4, X = G4 W0. G2 and G3 turn about lines parallel to h2 and so keep a point's
  component along h2: h2 . (G1^-1 W) = h2 . X, two theta1 (subproblem 4). Then G2 G3 X = G1^-1 W
  is planar: the distance from axis 2 gives two theta3 (subproblem 3), and theta2 turns the one
  point onto the other (subproblem 1).
- What is left is the angle that joint 5 keeps between h5 and h6:
  e(theta4) = h5 . R04^T (R_E h6) - h5 . h6 on each of the 4 sub-branches.

e is sampled on a fine grid of theta4 (`samples`, every 0.1 degree by default) on every
sub-branch; each sign change between two neighbours where both subproblems have solutions is
bisected to machine precision, joints 5 and 6 follow from the orientation, and every solution is
polished by Newton's method on the whole pose (the same product of exponentials) and kept when it
meets the pose to 1e-10 (metres plus radians). What this simple search can miss, and which it says:
a root within one sample of a fold (where a subproblem's two solutions meet and e is steep like a
square root, with no sign change left between the last samples), and two roots closer than one
sample (no sign change at all). `classify_missed` names the cause for each solution bezga finds
and this reference does not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

RESIDUAL = 1e-10  # metres + radians, as bezga's search (ik_search.hpp kSearchResidual)
SAME = 1e-6  # rad in every joint: one solution
INFEASIBLE = 1e-9  # how far a subproblem's cosine may pass 1 and count as met
BISECTIONS = 40  # halvings of a bracket (then Newton on the whole pose)


def wrapped(x):
    return (np.asarray(x) + math.pi) % (2 * math.pi) - math.pi


def _skew(h):
    return np.array([[0, -h[2], h[1]], [h[2], 0, -h[0]], [-h[1], h[0], 0]])


def _rot(h, c, s, v):
    """v (..., 3) turned about the unit axis h (3,) by the angle with cosine c and sine s (Rodrigues)."""
    return c[..., None] * v + s[..., None] * (v @ _skew(h).T) + ((1 - c) * (v @ h))[..., None] * h


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _rot_matrices(h, theta):
    """Rotations about the unit axis h by the angles theta (M,): (M, 3, 3)."""
    k = np.array([[0, -h[2], h[1]], [h[2], 0, -h[0]], [-h[1], h[0], 0]])
    theta = np.asarray(theta)
    return np.eye(3) + np.sin(theta)[:, None, None] * k + (1 - np.cos(theta))[:, None, None] * (k @ k)


@dataclass
class JointLines:
    """The arm's joint axes at q = 0: directions h (6, 3), points p (6, 3) on them, the point w0 where
    axes 5 and 6 meet, the flange pose at q = 0, and the sign of each user joint about its h."""

    h: np.ndarray
    p: np.ndarray
    w0: np.ndarray
    flange0: np.ndarray
    signs: np.ndarray

    @classmethod
    def of(cls, robot) -> JointLines:
        frames = np.asarray(robot.frames(np.zeros(6)))
        h = frames[:6, :3, 2].copy()
        p = frames[:6, :3, 3].copy()
        # Axes 5 and 6 meet: the point of axis 5 nearest axis 6.
        n = np.cross(h[4], h[5])
        if np.linalg.norm(n) < 1e-9:
            raise ValueError(f"axes 5 and 6 are parallel ({h[4]}, {h[5]}): they do not meet at one point")
        a = np.array([h[4], -h[5]]).T
        t = np.linalg.lstsq(a, p[5] - p[4], rcond=None)[0]
        w0 = p[4] + t[0] * h[4]
        gap = np.linalg.norm(w0 - (p[5] + t[1] * h[5]))
        if gap > 1e-9:
            raise ValueError(f"axes 5 and 6 miss each other by {gap:.4g} m: this reference needs them to meet")
        if np.linalg.norm(np.cross(h[1], h[2])) > 1e-9:
            raise ValueError(f"axes 2 and 3 are not parallel ({h[1]}, {h[2]}): this reference needs them parallel")
        return cls(h, p, w0, np.asarray(robot.fk(np.zeros(6))), np.asarray(robot.signs, dtype=float))

    def fk(self, theta):
        """E = G1 ... G6 for product-of-exponentials angles theta (N, 6): rotations (N, 3, 3) and the
        image of the origin (N, 3), with every joint's moved line for the Jacobian."""
        theta = np.atleast_2d(theta)
        n = len(theta)
        r = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
        t = np.zeros((n, 3))
        axes = np.zeros((n, 6, 3))
        points = np.zeros((n, 6, 3))
        for i in range(6):
            axes[:, i] = r @ self.h[i]
            points[:, i] = np.einsum("nij,j->ni", r, self.p[i]) + t
            ri = _rot_matrices(self.h[i], theta[:, i])
            # G_i: x -> p_i + R_i (x - p_i); composed on the right of what came before.
            t = t + np.einsum("nij,nj->ni", r, self.p[i] - np.einsum("nij,j->ni", ri, self.p[i]))
            r = r @ ri
        return r, t, axes, points

    def pose_error(self, theta, r_target, t_target):
        """Position and rotation-vector errors (N, 6) of E(theta) against the target E."""
        r, t, _, _ = self.fk(theta)
        e = np.empty((len(theta), 6))
        e[:, :3] = t_target - t
        d = r_target @ np.transpose(r, (0, 2, 1))
        angle = np.arccos(np.clip((np.trace(d, axis1=1, axis2=2) - 1) / 2, -1, 1))
        v = np.stack([d[:, 2, 1] - d[:, 1, 2], d[:, 0, 2] - d[:, 2, 0], d[:, 1, 0] - d[:, 0, 1]], axis=1)
        sin = np.sin(angle)
        scale = np.where(sin > 1e-12, angle / np.maximum(2 * sin, 1e-300), 0.5)
        e[:, 3:] = v * scale[:, None]
        return e

    def polish(self, theta, r_target, t_target, steps=6):
        """Newton's method on the whole pose (the space Jacobian of the product of exponentials):
        the angles and their final residual (metres + radians)."""
        theta = theta.copy()
        err = self.pose_error(theta, r_target, t_target)
        res = np.linalg.norm(err[:, :3], axis=1) + np.linalg.norm(err[:, 3:], axis=1)
        for _ in range(steps):
            _, t, axes, points = self.fk(theta)
            j = np.empty((len(theta), 6, 6))
            j[:, :3, :] = np.transpose(np.cross(axes, t[:, None, :] - points), (0, 2, 1))
            j[:, 3:, :] = np.transpose(axes, (0, 2, 1))
            ok = np.abs(np.linalg.det(j)) > 1e-14
            step = np.zeros_like(theta)
            step[ok] = np.linalg.solve(j[ok], err[ok][..., None])[..., 0]
            candidate = theta + step
            cerr = self.pose_error(candidate, r_target, t_target)
            cres = np.linalg.norm(cerr[:, :3], axis=1) + np.linalg.norm(cerr[:, 3:], axis=1)
            better = cres < res
            theta[better], err[better], res[better] = candidate[better], cerr[better], cres[better]
        return theta, res


class Joint4Search:
    """The search over theta4 for the poses F (N, 4, 4), with its subproblems vectorised over any
    number of (pose, theta4, sub-branch) triples."""

    def __init__(self, lines: JointLines, poses):
        self.l = lines
        poses = np.asarray(poses, dtype=float).reshape(-1, 4, 4)
        e = poses @ np.linalg.inv(lines.flange0)
        self.r_e = e[:, :3, :3]
        self.t_e = e[:, :3, 3]
        self.w = np.einsum("nij,j->ni", self.r_e, lines.w0) + self.t_e
        self.z6 = self.r_e @ lines.h[5]
        h, p = lines.h, lines.p
        self.h56 = float(h[4] @ h[5])
        d = p[2] - p[1]
        self.d_perp = d - (h[1] @ d) * h[1]

    def remainder(self, pose, theta4, branch):
        """Joints 1-3 and e at (pose index, theta4, sub-branch 2 * (theta1 root) + theta3 root)
        arrays of one shape: (theta1, theta2, theta3, e, slack1, slack3), the slacks 1 - |cosine|
        of subproblems 4 and 3 (negative where one has no solution)."""
        h, p = self.l.h, self.l.p
        h1, h2, h3, h4, h5 = h[0], h[1], h[2], h[3], h[4]
        c4, s4 = np.cos(theta4), np.sin(theta4)
        x = p[3] + _rot(h4, c4, s4, np.broadcast_to(self.l.w0 - p[3], theta4.shape + (3,)))
        # Subproblem 4: h2 . (p1 + R(h1, -theta1)(W - p1)) = h2 . X.
        v = self.w[pose] - p[0]
        h1v = v @ h1
        a1 = v @ h2 - h1v * (h1 @ h2)
        b1 = v @ np.cross(h1, h2)  # -h2 . (h1 x v)
        c1_const = h1v * (h1 @ h2)
        rho1 = np.hypot(a1, b1)
        x1 = (x @ h2 - p[0] @ h2 - c1_const) / np.where(rho1 > 0, rho1, 1)
        sign1 = np.where(branch // 2 == 0, 1.0, -1.0)
        t1 = np.arctan2(b1, a1) + sign1 * np.arccos(np.clip(x1, -1, 1))
        c1, s1 = np.cos(t1), np.sin(t1)
        g1w = p[0] + _rot(h1, c1, -s1, v)
        # Subproblem 3: the distance of G3 X from axis 2 is that of G1^-1 W.
        y = x - p[2]
        y_perp = y - (y @ h2)[..., None] * h2
        wr = g1w - p[1]
        w_perp = wr - (wr @ h2)[..., None] * h2
        a3 = y_perp @ self.d_perp
        b3 = y_perp @ np.cross(self.d_perp, h3)  # d_perp . (h3 x y_perp)
        k3 = 0.5 * (_dot(w_perp, w_perp) - self.d_perp @ self.d_perp - _dot(y_perp, y_perp))
        rho3 = np.hypot(a3, b3)
        x3 = k3 / np.where(rho3 > 0, rho3, 1)
        sign3 = np.where(branch % 2 == 0, 1.0, -1.0)
        t3 = np.arctan2(b3, a3) + sign3 * np.arccos(np.clip(x3, -1, 1))
        c3, s3 = np.cos(t3), np.sin(t3)
        # Subproblem 1: theta2 turns d_perp + R3 y_perp onto w_perp about h2.
        z = self.d_perp + _rot(h3, c3, s3, y_perp)
        t2 = np.arctan2(_dot(z, w_perp @ _skew(h2)), _dot(z, w_perp))  # h2 . (z x w_perp) = z . (w_perp x h2)
        c2, s2 = np.cos(t2), np.sin(t2)
        # e: the angle joint 5 keeps, h5 . R04^T z6 - h5 . h6.
        u = _rot(h1, c1, -s1, self.z6[pose])
        u = _rot(h2, c2, -s2, u)
        u = _rot(h3, c3, -s3, u)
        u = _rot(h4, c4, -s4, u)
        e = u @ h5 - self.h56
        return t1, t2, t3, e, 1 - np.abs(x1), 1 - np.abs(x3)

    def wrist(self, pose, theta):
        """theta5 and theta6 from the orientation, given theta1-4 (M, 6)."""
        h = self.l.h
        r04 = _rot_matrices(h[0], theta[:, 0]) @ _rot_matrices(h[1], theta[:, 1])
        r04 = r04 @ _rot_matrices(h[2], theta[:, 2]) @ _rot_matrices(h[3], theta[:, 3])
        v = np.einsum("nji,nj->ni", r04, self.z6[pose])
        a = h[5] - (h[4] @ h[5]) * h[4]
        b = v - (v @ h[4])[:, None] * h[4]
        theta[:, 4] = np.arctan2(np.cross(a, b) @ h[4], b @ a)
        r6 = np.transpose(r04 @ _rot_matrices(h[4], theta[:, 4]), (0, 2, 1)) @ self.r_e[pose]
        xa = np.cross(h[5], [1.0, 0, 0]) if abs(h[5][0]) < 0.9 else np.cross(h[5], [0, 1.0, 0])
        xa /= np.linalg.norm(xa)
        ya = r6 @ xa
        theta[:, 5] = np.arctan2(np.cross(xa, ya) @ h[5], ya @ xa)
        return theta


def solutions(robot, poses, samples=3600, lines: JointLines | None = None, chunk=100):
    """Every solution this reference finds for each pose: a list of (k, 6) arrays of user joint
    angles (wrapped to (-pi, pi]), each meeting the pose to RESIDUAL."""
    lines = lines or JointLines.of(robot)
    poses = np.asarray(poses, dtype=float).reshape(-1, 4, 4)
    out: list[np.ndarray] = []
    for start in range(0, len(poses), chunk):
        out += _solutions(lines, poses[start : start + chunk], samples)
    return out


def _solutions(lines: JointLines, poses, samples):
    search = Joint4Search(lines, poses)
    n = len(poses)
    grid = -math.pi + 2 * math.pi * np.arange(samples + 1) / samples
    pose_idx, sample_idx, branch = np.meshgrid(np.arange(n), np.arange(samples + 1), np.arange(4), indexing="ij")
    _, _, _, e, slack1, slack3 = search.remainder(pose_idx, grid[sample_idx], branch)
    met = (slack1 >= -INFEASIBLE) & (slack3 >= -INFEASIBLE)
    # Brackets of a root: a sign change between neighbours where both subproblems are met, and
    # between a met sample and the fold next to it (where the neighbour is not met).
    change = met[:, :-1] & met[:, 1:] & ((e[:, :-1] < 0) != (e[:, 1:] < 0))
    pi_, si, bi = np.nonzero(change)
    lo, hi, e_lo = grid[si], grid[si + 1], e[pi_, si, bi]
    fp, fs, fb = np.nonzero(met[:, :-1] != met[:, 1:])
    fold_met_lo = met[fp, fs, fb]
    inside = np.where(fold_met_lo, grid[fs], grid[fs + 1])  # the met end
    outside = np.where(fold_met_lo, grid[fs + 1], grid[fs])
    for _ in range(BISECTIONS):
        mid = 0.5 * (inside + outside)
        _, _, _, _, s1, s3 = search.remainder(fp, mid, fb)
        now_met = (s1 >= -INFEASIBLE) & (s3 >= -INFEASIBLE)
        inside, outside = np.where(now_met, mid, inside), np.where(now_met, outside, mid)
    e_fold = search.remainder(fp, inside, fb)[3]
    e_end = np.where(fold_met_lo, e[fp, fs, fb], e[fp, fs + 1, fb])
    end = np.where(fold_met_lo, grid[fs], grid[fs + 1])
    crossed = (e_fold < 0) != (e_end < 0)
    pi_ = np.concatenate([pi_, fp[crossed]])
    bi = np.concatenate([bi, fb[crossed]])
    lo = np.concatenate([lo, end[crossed]])
    hi = np.concatenate([hi, inside[crossed]])
    e_lo = np.concatenate([e_lo, e_end[crossed]])
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        e_mid = search.remainder(pi_, mid, bi)[3]
        same_side = (e_mid < 0) == (e_lo < 0)
        lo = np.where(same_side, mid, lo)
        e_lo = np.where(same_side, e_mid, e_lo)
        hi = np.where(same_side, hi, mid)
    theta4 = 0.5 * (lo + hi)
    t1, t2, t3, _, _, _ = search.remainder(pi_, theta4, bi)
    theta = np.zeros((len(pi_), 6))
    theta[:, 0], theta[:, 1], theta[:, 2], theta[:, 3] = t1, t2, t3, theta4
    theta = search.wrist(pi_, theta)
    theta, residual = lines.polish(theta, search.r_e[pi_], search.t_e[pi_])
    keep = residual <= RESIDUAL
    q = wrapped(theta * lines.signs)
    found: list[list[np.ndarray]] = [[] for _ in range(n)]
    for i, qi in zip(pi_[keep], q[keep]):
        if not any(np.abs(wrapped(qi - other)).max() < SAME for other in found[i]):
            found[i].append(qi)
    return [np.array(x).reshape(-1, 6) for x in found]


def matched(a, b, tolerance):
    """For each row of a, whether some row of b is within tolerance (each joint modulo 2 pi)."""
    if len(a) == 0:
        return np.zeros(0, bool)
    if len(b) == 0:
        return np.zeros(len(a), bool)
    d = np.abs(wrapped(a[:, None, :] - b[None, :, :])).max(axis=2)
    return d.min(axis=1) < tolerance


def classify_missed(robot, pose, q_missed, samples, lines: JointLines | None = None):
    """Why this reference's grid missed the solution q_missed (user angles) of the pose: "fold"
    when a subproblem of its sub-branch loses its solutions within one sample of its theta4,
    "close pair" when e has another root on the same sub-branch within one sample, else
    "unexplained"."""
    lines = lines or JointLines.of(robot)
    search = Joint4Search(lines, pose)
    theta = wrapped(np.asarray(q_missed) * lines.signs)
    step = 2 * math.pi / samples
    best = None
    for b in range(4):
        t1, t2, t3, e, s1, s3 = search.remainder(np.zeros(1, int), np.array([theta[3]]), np.array([b]))
        d = np.abs(wrapped(np.array([t1[0], t2[0], t3[0]]) - theta[:3])).max()
        if best is None or d < best[0]:
            best = (d, b)
    branch = best[1]
    fine = theta[3] + np.linspace(-1.5 * step, 1.5 * step, 3001)
    _, _, _, e, s1, s3 = search.remainder(np.zeros(fine.shape, int), fine, np.full(fine.shape, branch))
    if (s1 < -INFEASIBLE).any() or (s3 < -INFEASIBLE).any():
        return "fold"
    crossings = np.count_nonzero((e[:-1] < 0) != (e[1:] < 0))
    if crossings != 1:
        return "close pair"
    return "unexplained"
