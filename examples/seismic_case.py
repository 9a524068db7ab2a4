"""The rotor case of *Seismic analysis of rotating mechanical systems* (the paper's beam and rigid models, and a
synthetic stand-in for its El Centro record), for the seismic notebook and tests.

The paper gives the masses (rotor 24,000 kg, flywheel 5,000 kg), moments (4.57e3 and 2,500 kg m^2, read as polar
moments), speed (3000 rpm), length (8.5 m, 19 elements) and the El Centro record, nothing else; the values not
in the paper are stated in :func:`seismic_models` and :func:`seismic_record`.

    import sys; sys.path.insert(0, "examples")
    from seismic_case import seismic_models, seismic_record
"""
import math

from rotorjax.analysis.base.ground_motion import kanai_tajimi
from rotorjax.analysis.base.seismic import mass_properties, rigid_rotor, rocking_from_translation
from rotorjax.model import Bearing, Disk, Material, Rotor, ShaftElement
from rotorjax.units import G0

__all__ = ["seismic_models", "seismic_record"]


def seismic_record(duration=10.0, dt=0.005, pga=0.35 * G0, vertical=2.0 / 3.0, wave_speed=500.0, seed=0):
    """Synthetic stand-in for the El Centro record of the seismic-analysis paper: ``(translation, translation + rocking)``.

    Kanai-Tajimi ground motion for firm soil (``omega_g = 15.6 rad/s, zeta_g = 0.6``, Kanai 1957 / Tajimi
    1960 as used by :func:`kanai_tajimi`), horizontal along base x with peak ``pga`` [m/s^2] (0.35 g, the
    order of El Centro 1940 N-S, 0.32 g), vertical along y at ``vertical`` times it (the customary 2/3), the
    Jennings-Housner-Tsai envelope; the rocking of :func:`rocking_from_translation` with an apparent wave speed
    ``wave_speed`` [m/s] (a stated, plausible value for firm soil; the seismic-analysis paper gives none).
    """
    tr = kanai_tajimi(duration, dt, pga=pga, axes=(1.0, vertical, 0.0), seed=seed)
    return tr, rocking_from_translation(tr, wave_speed)


def seismic_models(n_elements=19, k=1e9, c=1e6, flywheel_node=17, bearing_nodes=(2, 15)):
    """Beam and rigid models of the seismic-analysis paper's rotor: ``(beam Rotor, RigidRotor, origin)``.

    From the paper: 8.5 m, 24,000 kg rotor of polar moment 4.57e3 kg m^2, 5,000 kg flywheel of polar moment
    2,500 kg m^2, 19 elements. Stated here (not in the paper): a uniform hollow steel shaft (E = 210 GPa, rho
    = 7850 kg/m^3) whose outer/inner diameters 0.995/0.730 m give both the mass (``rho pi (R^2 - r^2) L``) and
    the polar moment (``m (R^2 + r^2) / 2``); the flywheel a 2 m diameter disk (``Ip = m R^2 / 2`` = 2,500),
    ``Id = Ip / 2``, at node ``flywheel_node``; isotropic bearings ``k`` [N/m], ``c`` [N s/m] (a large
    turbine-generator's oil film) at ``bearing_nodes``. The rigid model has the beam model's total mass,
    centre of mass and moments (:func:`mass_properties`); ``origin`` (the base reference point) is midway
    between the bearings.
    """
    L, m_rotor, Ip_rotor, rho = 8.5, 24000.0, 4.57e3, 7850.0
    d2 = m_rotor / (rho * math.pi * L)                 # R^2 - r^2
    s2 = 2.0 * Ip_rotor / m_rotor                      # R^2 + r^2
    D, Di = 2.0 * math.sqrt(0.5 * (s2 + d2)), 2.0 * math.sqrt(0.5 * (s2 - d2))
    steel = Material(E=2.1e11, rho=rho, nu=0.3)
    els = [ShaftElement(L=L / n_elements, outer_diameter=D, inner_diameter=Di, material=steel)
           for _ in range(n_elements)]
    brg = [Bearing(n, kxx=k, cxx=c, name=f"bearing {j + 1}") for j, n in enumerate(bearing_nodes)]
    beam = Rotor(els, disks=[Disk(flywheel_node, 5000.0, 1250.0, 2500.0, name="flywheel")], bearings=brg)
    mp = mass_properties(beam)
    zb = [float(beam.nodes_pos[n]) for n in bearing_nodes]
    rigid = rigid_rotor(mp["m"], mp["Id"], mp["Ip"], mp["z_G"], zb, brg)
    return beam, rigid, 0.5 * (zb[0] + zb[1])
