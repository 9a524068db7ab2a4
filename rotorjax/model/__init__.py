"""Model building blocks: materials, elements, bearings, the rotor and its assembly."""
from .assembly import System, assemble
from .bearing import Bearing, BearingParams, Support, SupportParams
from .disk import Disk
from .edit import add_bearings, add_nodal
from .material import Material
from .nodal import NodalElement, magnetic_pull, magnetic_stiffness, point_mass
from .rotor import DiskParams, Names, Rotor, ShaftParams, Topology
from .shaft import ShaftElement, element_matrices, shaft_element_matrices, shear_coefficient

__all__ = ["System", "assemble", "Bearing", "BearingParams", "Support", "SupportParams", "Disk", "add_bearings",
           "add_nodal", "Material", "NodalElement", "magnetic_pull", "magnetic_stiffness", "point_mass",
           "DiskParams", "Names", "Rotor", "ShaftParams", "Topology", "ShaftElement", "element_matrices",
           "shaft_element_matrices", "shear_coefficient"]
