"""``barchain.openmdao.FlutterComponent``: barchain's flutter analysis as an OpenMDAO
``ExplicitComponent`` — inputs are case fields (absolute values, or scale factors on the base
case), outputs the flutter speed, flutter frequency and divergence speed, with analytic partials
from the eigenvalue sensitivities of theory.md §G (``barchain flutter --gradient``) or finite
differences (``partials="fd"``)."""

from __future__ import annotations

from typing import Dict, List, Optional, Union

import openmdao.api as om

from . import Case, flutter

#: Output name → the field of :class:`barchain.Sensitivity` that is its derivative, and its unit.
OUTPUTS = {
    "flutter_speed": ("flutter_speed_m_s", "m/s"),
    "flutter_frequency": ("flutter_frequency_hz", "Hz"),
    "divergence_speed": ("divergence_speed_m_s", "m/s"),
}


def _input_names(fields: Union[List[str], Dict[str, str]]) -> Dict[str, str]:
    if isinstance(fields, dict):
        return dict(fields)
    named = {}
    for field in fields:
        if "+" in field:
            raise ValueError(f"fields: {field!r} scales several fields together: give it a name, fields={{'name': {field!r}}}")
        named[field.replace(".", ":")] = field
    return named


class FlutterComponent(om.ExplicitComponent):
    """Flutter speed, flutter frequency and divergence speed of a barchain case.

    Options: ``case`` (a :class:`barchain.Case`); ``fields``: the case fields that are inputs, a
    list (input names are the paths with ``:`` for ``.``, e.g. ``structure:GJ``) or a dict
    ``{input_name: field}`` where a field may be a group ``structure.mass+structure.inertia``;
    ``scaled``: inputs are factors on the base case's values (default 1, required for groups);
    ``aero``, ``flow``, ``method``, ``speeds`` as in :func:`barchain.flutter`; ``partials``:
    ``"exact"`` (§G sensitivities) or ``"fd"``. A case with no flutter or no divergence in the
    speed range raises ``openmdao.api.AnalysisError`` (widen ``speeds``).
    """

    def initialize(self) -> None:
        self.options.declare("case", types=Case)
        self.options.declare("fields", types=(list, dict))
        self.options.declare("scaled", types=bool, default=False)
        self.options.declare("aero", default="sst", values=["sst", "tst", "mst"])
        self.options.declare("flow", default="unsteady", values=["unsteady", "squ"])
        self.options.declare("method", default=None, allow_none=True, values=[None, "pk", "p", "ss"])
        self.options.declare("speeds", default=None, allow_none=True)
        self.options.declare("partials", default="exact", values=["exact", "fd"])

    def setup(self) -> None:
        self._fields = _input_names(self.options["fields"])
        case: Case = self.options["case"]
        self._base: Dict[str, List[float]] = {}
        for name, field in self._fields.items():
            parts = field.split("+")
            if len(parts) > 1 and not self.options["scaled"]:
                raise ValueError(f"fields: {field!r} is a group: groups are scale factors (scaled=True)")
            self._base[name] = [case.get(p) for p in parts]
            self.add_input(name, val=1.0 if self.options["scaled"] else self._base[name][0])
        for output, (_, units) in OUTPUTS.items():
            self.add_output(output, units=units)
        self._last: Optional[tuple] = None
        if self.options["partials"] == "fd":
            self.declare_partials("*", "*", method="fd", form="central", step=1e-4, step_calc="rel_avg")
        else:
            self.declare_partials("*", "*")

    def _case(self, inputs) -> Case:
        values = {}
        for name, field in self._fields.items():
            x = float(inputs[name][0])
            for part, base in zip(field.split("+"), self._base[name]):
                values[part] = x * base if self.options["scaled"] else x
        return self.options["case"].with_values(values)

    def _analyse(self, inputs):
        key = tuple(float(inputs[name][0]) for name in self._fields)
        if self._last is None or self._last[0] != key:
            gradient = list(self._fields.values()) if self.options["partials"] == "exact" else None
            o = self.options
            result = flutter(self._case(inputs), aero=o["aero"], flow=o["flow"], method=o["method"], speeds=o["speeds"], gradient=gradient)
            if result.flutter is None or result.divergence is None:
                missing = "flutter" if result.flutter is None else "divergence"
                raise om.AnalysisError(f"{self.pathname}: no {missing} in the speed range at inputs {dict(zip(self._fields, key))}: widen `speeds`")
            self._last = (key, result)
        return self._last[1]

    def compute(self, inputs, outputs) -> None:
        result = self._analyse(inputs)
        outputs["flutter_speed"] = result.flutter.speed_m_s
        outputs["flutter_frequency"] = result.flutter.frequency_hz
        outputs["divergence_speed"] = result.divergence.speed_m_s

    def compute_partials(self, inputs, partials) -> None:
        if self.options["partials"] == "fd":
            return  # OpenMDAO differences compute() itself
        result = self._analyse(inputs)
        for name, field in self._fields.items():
            sensitivity = result.gradient[field]
            # Per unit of the field: a factor x on the base value b gives b × d/dfield. A group's
            # derivative is per unit relative change of its current values (x b), i.e. x × d/dx.
            x = float(inputs[name][0])
            chain = 1.0 / x if "+" in field else (self._base[name][0] if self.options["scaled"] else 1.0)
            for output, (attribute, _) in OUTPUTS.items():
                value = getattr(sensitivity, attribute)
                if value is None:
                    raise om.AnalysisError(f"{self.pathname}: d{output}/d{name} is undefined here ({'; '.join(result.gradient_nonsmooth or [])}): use partials='fd'")
                partials[output, name] = value * chain
