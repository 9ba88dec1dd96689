"""Plain parameter types and option names that both sides of the seam use.

The systems (`systems/`) are built from these; the schema (`scenarios/`) describes them in a
scenario file. Neither side may import the other (docs/design.md, "The seam"), so what both
need lives here, below both: plain data and its validation, the standard library only.
`tests/test_seam.py` keeps it that way.
"""

import dataclasses
import math
import numbers

__all__ = ["RIDGE_SCORES", "LuGreParameters"]

RIDGE_SCORES = ("transversal", "printed")
"""Algorithm 3.2.3's ridge score (`FacetSelector`'s `ridge_score`, a scenario's
``selection.ridge_score``): "transversal" ||(a_j ydot, a_j y + b_j)||, the thesis's text, or
"printed" ||(Q_j ydot, a_j y + b_j)||, its formula as printed (docs/thesis_corrections.md)."""


@dataclasses.dataclass
class LuGreParameters:
    """LuGre friction parameters of one revolute joint (thesis section 3.4.1; SI units,
    torques in N m).

    The defaults describe a small geared lab-arm joint: breakaway torque 0.5 N m, sliding
    torque 0.3 N m, reached within a few hundredths of a rad/s, a pre-sliding (stiction) range
    of Fs / sigma0 = 0.5 mrad, and bristle damping that gives the pre-sliding mode of a
    1e-3 kg m^2 reflected inertia a damping ratio of about 0.5 (sigma1 ~ sqrt(sigma0 J)).

    One type for the system (`systems.friction.LuGreFriction`) and the scenario file (a
    scenario's ``friction.joints`` entries, `scenarios.LuGreJoint`). Loadable with
    ``pydrake.common.yaml.yaml_load_typed(schema=LuGreParameters, data=...)``;
    ``yaml_load_typed`` assigns the fields after construction, so ``__post_init__`` only checks
    the defaults: call ``Validate()`` on loaded values (``LuGreFriction`` and the schema do).
    """

    stiffness: float = 1.0e3
    """sigma0, bristle stiffness (N m/rad); the pre-sliding spring constant. Must be > 0."""

    damping: float = 1.0
    """sigma1, bristle damping (N m s/rad); acts on the bristle rate zdot. Must be >= 0."""

    viscous: float = 0.05
    """sigma2, viscous friction coefficient (N m s/rad). Must be >= 0."""

    coulomb: float = 0.3
    """Fc, Coulomb (sliding) friction torque (N m). Must satisfy 0 <= Fc <= Fs."""

    stiction: float = 0.5
    """Fs, static (breakaway) friction torque (N m). Must be > 0 and >= Fc."""

    stribeck_velocity: float = 0.05
    """v_s, Stribeck velocity (rad/s), the thesis's 1 / alpha. Must be > 0."""

    stribeck_exponent: float = 1.0
    """Exponent of |v| / v_s in s(v) (dimensionless): 1 is the thesis's eq. (3.22), 2 Canudas
    de Wit's. Must be > 0."""

    def __post_init__(self):
        self.Validate()

    def Problems(self) -> list[tuple[str, str]]:
        """(field, requirement) of every parameter out of its physical range; [] if none."""
        problems = []

        def Require(condition, field: str, requirement: str) -> None:
            value = getattr(self, field)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                problems.append((field, "must be a number"))
            elif not (math.isfinite(value) and condition(value)):
                problems.append((field, requirement))

        Require(lambda x: x > 0, "stiffness", "must be finite and > 0")
        Require(lambda x: x >= 0, "damping", "must be finite and >= 0")
        Require(lambda x: x >= 0, "viscous", "must be finite and >= 0")
        Require(lambda x: x >= 0, "coulomb", "must be finite and >= 0")
        # s(v) lies between Fc and Fs and divides the bristle rate: Fs > 0 keeps it positive.
        Require(lambda x: x > 0, "stiction", "must be finite and > 0")
        if not any(field in ("coulomb", "stiction") for field, _ in problems):
            Require(
                lambda x: x >= self.coulomb, "stiction", f"must be >= coulomb ({self.coulomb!r})"
            )
        Require(lambda x: x > 0, "stribeck_velocity", "must be finite and > 0")
        Require(lambda x: x > 0, "stribeck_exponent", "must be finite and > 0")
        return problems

    def Validate(self) -> None:
        """Raises ValueError, naming the field, if a parameter is out of its physical range."""
        for field, requirement in self.Problems()[:1]:
            raise ValueError(f"LuGreParameters.{field} = {getattr(self, field)!r}: {requirement}")

    def Scaled(self, scale: float) -> "LuGreParameters":
        """The torques times `scale` > 0: stiffness, damping, viscous, Coulomb and stiction (a
        relative friction error 1 + e); the Stribeck velocity and exponent kept."""
        return dataclasses.replace(
            self,
            stiffness=self.stiffness * scale,
            damping=self.damping * scale,
            viscous=self.viscous * scale,
            coulomb=self.coulomb * scale,
            stiction=self.stiction * scale,
        )
