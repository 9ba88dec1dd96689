from polystab_drake.systems.friction import LuGreFriction as LuGreFriction
from polystab_drake.systems.friction import LuGreParameters as LuGreParameters
from polystab_drake.systems.friction import MakeLuGreFrictionSymbolic as MakeLuGreFrictionSymbolic
from polystab_drake.systems.friction import MakeVelocitySelector as MakeVelocitySelector
from polystab_drake.systems.friction import SteadyStateFriction as SteadyStateFriction
from polystab_drake.systems.friction import StribeckFunction as StribeckFunction
from polystab_drake.systems.path_following import NestedPathFollowing as NestedPathFollowing
from polystab_drake.systems.robust import LyapunovRedesignCommand as LyapunovRedesignCommand
from polystab_drake.systems.robust import NominalLyapunovMatrix as NominalLyapunovMatrix
from polystab_drake.systems.robust import (
    TransversalLyapunovRedesign as TransversalLyapunovRedesign,
)
from polystab_drake.systems.robust import TransversalPID as TransversalPID
from polystab_drake.systems.tracking import ExosystemTracking as ExosystemTracking
from polystab_drake.systems.tracking import SolveRegulatorEquations as SolveRegulatorEquations
from polystab_drake.systems.tracking import (
    SurfaceExosystemTracking as SurfaceExosystemTracking,
)
