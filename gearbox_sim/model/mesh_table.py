"""Tabulated mesh functions: the contract between the gear-mesh library and the integrator.

The gear-mesh library (:mod:`gearbox_sim.model.mesh_stiffness` and friends) computes, for each of
the two meshes, everything the equations of motion need as a function of the rotation angle of the
mesh's *reference gear* (the gear whose tachometer pulse defines angle 0 for that mesh: gear 1 for
mesh 1-2, gear 3 for mesh 3-4).  The integrator only interpolates these tables (linear, periodic),
so the physics lives in one place and the compiled kernel stays small.

Conventions
-----------
* Angles in rad, lengths in m, stiffness in N/m along the line of action (the translational
  stiffness ``k_mb = K_m / r_b**2`` of eq. [1]), friction arms in m.
* The grid is uniform over ``revolutions`` revolutions of the reference gear (1 unless the
  mesh's *wheel* is cracked: then one revolution of the wheel, ``Z_wheel / Z_ref`` reference
  revolutions): ``angle[i] = 2*pi*revolutions*i/n``; the integrator takes the reference angle
  modulo ``2*pi*revolutions``. Tooth 1 of the reference gear enters the mesh at angle 0; teeth are
  numbered 1..Z in the direction of rotation.
* Up to ``max_pairs`` tooth pairs are in contact at once; unused pair slots hold zeros
  (and tooth number 0).
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MeshTable:
    """Mesh functions of one gear mesh over ``revolutions`` revolutions of its reference gear.

    Attributes
    ----------
    name : str
        ``"mesh12"`` or ``"mesh34"``.
    reference_gear : int
        Index (0..3) of the gear whose angle indexes the table (0 for mesh 1-2, 2 for mesh 3-4).
    angle : ndarray, shape (n,)
        Reference-gear rotation angle, rad, uniform on [0, 2*pi*revolutions).
    stiffness : ndarray, shape (n,)
        Total translational mesh stiffness along the line of action, N/m (pairs in parallel).
    pair_stiffness : ndarray, shape (n, max_pairs)
        Stiffness of each tooth pair in contact, N/m; 0 where the slot is unused.
    pair_tooth : ndarray of int, shape (n, max_pairs)
        Reference-gear tooth number (1-based) of each pair in contact; 0 where unused.
    load_share : ndarray, shape (n, max_pairs)
        Load-sharing ratio of each pair (``pair_stiffness / stiffness``); rows sum to 1.
    friction_coefficient : ndarray, shape (n, max_pairs)
        Signed dynamic friction coefficient of each pair (sign reverses at the pitch point).
    friction_arm_pinion, friction_arm_wheel : ndarray, shape (n, max_pairs)
        Friction moment arms ``r_f`` on the reference gear (pinion) and the mating gear, m.
    mu_eff : ndarray, shape (n,)
        ``sum_i load_share_i * mu_i``: the friction force is ``mu_eff * F`` (eqs. [31], [33]).
    arm_pinion_eff, arm_wheel_eff : ndarray, shape (n,)
        ``sum_i load_share_i * mu_i * r_f,i``, m: the friction moments are ``arm_*_eff * F``.
    profile_error : ndarray, shape (n,)
        Combined profile error of the two meshing teeth, eq. [2], m.
    revolutions : float
        Reference-gear revolutions the table spans (default 1; ``Z_wheel / Z_ref`` when the
        crack is on the mesh's wheel, so that the table holds one revolution of the cracked gear).
    """

    name: str
    reference_gear: int
    angle: np.ndarray
    stiffness: np.ndarray
    pair_stiffness: np.ndarray
    pair_tooth: np.ndarray
    load_share: np.ndarray
    friction_coefficient: np.ndarray
    friction_arm_pinion: np.ndarray
    friction_arm_wheel: np.ndarray
    mu_eff: np.ndarray
    arm_pinion_eff: np.ndarray
    arm_wheel_eff: np.ndarray
    profile_error: np.ndarray
    revolutions: float = 1.0

    @property
    def n(self):
        """Number of grid points over the table's span."""
        return int(self.angle.shape[0])

    def kernel_columns(self):
        """Columns the integrator interpolates, shape (n, 5), C-contiguous float64.

        Order: stiffness [N/m], mu_eff [-], arm_pinion_eff [m], arm_wheel_eff [m],
        profile_error [m].
        """
        return np.ascontiguousarray(np.column_stack([
            self.stiffness, self.mu_eff, self.arm_pinion_eff, self.arm_wheel_eff,
            self.profile_error]), dtype=np.float64)
