"""Model building blocks: materials, elements, bearings, the rotor and its assembly."""
from .assembly import System, assemble
from .bearing import Bearing, Support
from .disk import Disk
from .material import Material
from .nodal import NodalElement, magnetic_pull, magnetic_stiffness, point_mass
from .rotor import Rotor
from .shaft import ShaftElement, shaft_element_matrices, shear_coefficient

__all__ = ["System", "assemble", "Bearing", "Support", "Disk", "Material", "NodalElement", "magnetic_pull",
           "magnetic_stiffness", "point_mass", "Rotor", "ShaftElement", "shaft_element_matrices",
           "shear_coefficient"]
