"""The value checks of the schema's validation; each failure names the key path and the file."""

import math

import numpy as np

from polystab_drake.scenarios.scenario import ScenarioError


class Checker:
    """Collects the checks of one scenario; each failure names the key path and the file."""

    def __init__(self, where: str):
        self.where = where

    def Fail(self, key: str, message: str):
        raise ScenarioError(f"{self.where}: {key}: {message}")

    def Number(self, key, value, *, low=None, low_open=False, allow_inf=False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
            self.Fail(key, f"must be a number, got {value!r}")
        value = float(value)
        if math.isnan(value) or (math.isinf(value) and not (allow_inf and value > 0)):
            self.Fail(key, f"must be finite, got {value}")
        if low is not None:
            if low_open and not value > low:
                self.Fail(key, f"must be > {low:g}, got {value:g}")
            if not low_open and not value >= low:
                self.Fail(key, f"must be >= {low:g}, got {value:g}")
        return value

    def Positive(self, key, value, *, allow_inf=False) -> float:
        return self.Number(key, value, low=0.0, low_open=True, allow_inf=allow_inf)

    def Nonnegative(self, key, value) -> float:
        return self.Number(key, value, low=0.0)

    def Vector(self, key, values, size=None) -> np.ndarray:
        try:
            array = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            self.Fail(key, f"must be a list of numbers, got {values!r}")
        if array.ndim != 1:
            self.Fail(key, f"must be a flat list of numbers, got shape {array.shape}")
        if size is not None and array.size != size:
            self.Fail(key, f"needs {size} numbers, got {array.size}")
        if not np.all(np.isfinite(array)):
            self.Fail(key, f"must be finite, got {list(values)}")
        return array

    def Points(self, key, values, *, minimum) -> np.ndarray:
        try:
            array = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            self.Fail(key, "must be a list of [x, y, z] points")
        if array.ndim != 2 or array.shape[1] != 3:
            self.Fail(key, f"must be a list of [x, y, z] points, got shape {array.shape}")
        if len(array) < minimum:
            self.Fail(key, f"needs at least {minimum} points, got {len(array)}")
        bad = np.flatnonzero(~np.all(np.isfinite(array), axis=1))
        if len(bad):
            self.Fail(f"{key}[{bad[0]}]", f"must be finite, got {list(values[bad[0]])}")
        return array

    def Bool(self, key, value) -> None:
        if not isinstance(value, bool):
            self.Fail(key, f"must be true or false, got {value!r}")

    def Instance(self, key, value, kind, description: str) -> None:
        """Fails unless `value` is a `kind`: "must be `description`, got <its type>"."""
        if not isinstance(value, kind):
            self.Fail(key, f"must be {description}, got {type(value).__name__}")

    def Choice(self, key, value, choices):
        if value not in choices:
            self.Fail(key, f"must be one of {', '.join(choices)}, got {value!r}")

    def Gains(self, key, config, names):
        for name in names:
            self.Positive(f"{key}.{name}", getattr(config, name))
