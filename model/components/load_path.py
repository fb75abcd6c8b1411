"""Mechanical load path, paper section 3.2, eq. (7), with the disk-spring preload of Fig. 6.

Between the screw (axial position ``x_s``) and the upper gimbal (``x_g``), two parallel paths:
the preload disk springs (upper and lower stack, each preloaded to F_p, stiffness k_ds) and the
no-back contact stiffness k_p,u / k_p,l behind the backlash b_pb with contact damping d_pb.
For |x| below F_p/k_ds the two stacks give eq. (7)'s 2 k_ds x; beyond, the unloaded stack's residual
preload has vanished (Fig. 6: above 2 F_p) and only the loaded stack pushes. Eq. (7) gives the
spring branch no damping; the stacks carry a small assumed damping ``d_ds`` (interleaf friction of
the disk springs), without which the THS mass rings undamped on them at ~15 Hz.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def load_path_forces(x_rel, v_rel, F_p, k_ds, d_ds, k_pu, k_pl, b_pb, d_pb):
    """Return (force on the screw, upward positive; N_u; N_l; contact_u; contact_l).

    ``x_rel`` = screw axial displacement relative to the upper gimbal (m, positive up);
    ``N_u``, ``N_l`` are the normal forces on the upper / lower no-back friction disks (N):
    residual disk-spring force plus the no-back contact force once the backlash is closed
    (section 5.1: "the sum of preload force and load force with the backlash gap closed").
    """
    s_l = F_p - k_ds * x_rel          # lower stack compressed when the screw moves down
    if s_l > 0.0:
        s_l -= d_ds * v_rel
    if s_l < 0.0:
        s_l = 0.0
    s_u = F_p + k_ds * x_rel
    if s_u > 0.0:
        s_u += d_ds * v_rel
    if s_u < 0.0:
        s_u = 0.0
    c_l = 0.0
    pen_l = -x_rel - b_pb             # eq. (7), x_st <= -b_pb branch
    if pen_l > 0.0:
        c_l = k_pl * pen_l - d_pb * v_rel
        if c_l < 0.0:
            c_l = 0.0
    c_u = 0.0
    pen_u = x_rel - b_pb              # eq. (7), x_st >= b_pb branch
    if pen_u > 0.0:
        c_u = k_pu * pen_u + d_pb * v_rel
        if c_u < 0.0:
            c_u = 0.0
    n_l = s_l + c_l
    n_u = s_u + c_u
    return n_l - n_u, n_u, n_l, c_u, c_l
