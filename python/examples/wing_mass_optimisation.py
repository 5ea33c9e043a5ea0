"""Minimise the structural mass of Goland's wing subject to a flutter margin U_F ≥ 1.15 × U_design.

Design variables: the bending and torsional stiffness scale factors s_EI, s_GJ (0.7 … 2). The
structure's share of the mass grows with its stiffness (skin and spar thickness):
m = m0 (1 − f_b − f_t + f_b s_EI + f_t s_GJ), the section inertia scales with it. The flutter
speed comes from barchain.openmdao.FlutterComponent with analytic partials (theory.md §G).

    python3 python/examples/wing_mass_optimisation.py
"""

from __future__ import annotations

import pathlib
import sys

import openmdao.api as om

import barchain
from barchain.openmdao import FlutterComponent

GOLAND = pathlib.Path(__file__).resolve().parents[2] / "cases" / "goland.toml"
#: The mass shares of the bending and torsion structure at the base design.
BENDING_SHARE, TORSION_SHARE = 0.2, 0.3
MARGIN = 1.15


def build_problem(case: barchain.Case, design_speed_m_s: float, speeds: str = "40:300:4") -> om.Problem:
    """The optimisation problem (not yet set up)."""
    prob = om.Problem(reports=False)
    model = prob.model
    model.add_subsystem(
        "mass_scale",
        om.ExecComp(f"s_m = 1 - {BENDING_SHARE} - {TORSION_SHARE} + {BENDING_SHARE} * s_EI + {TORSION_SHARE} * s_GJ", s_m=1.0, s_EI=1.0, s_GJ=1.0),
        promotes=["*"],
    )
    fields = {"s_EI": "structure.EI", "s_GJ": "structure.GJ", "s_m": "structure.mass+structure.inertia"}
    model.add_subsystem("flutter", FlutterComponent(case=case, fields=fields, scaled=True, speeds=speeds), promotes=["*"])
    wing_mass = case.get("structure.mass") * case.get("wing.semi_span")
    model.add_subsystem("mass", om.ExecComp(f"wing_mass = {wing_mass} * s_m", wing_mass={"units": "kg"}), promotes=["*"])
    model.add_subsystem("margin", om.ExecComp(f"margin = flutter_speed / {MARGIN * design_speed_m_s}", flutter_speed={"units": "m/s"}), promotes=["*"])
    model.add_design_var("s_EI", lower=0.7, upper=2.0)
    model.add_design_var("s_GJ", lower=0.7, upper=2.0)
    model.add_objective("wing_mass", ref=100.0)
    model.add_constraint("margin", lower=1.0)
    prob.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", tol=1e-9, maxiter=50, disp=False)
    return prob


def main() -> int:
    case = barchain.Case.load(GOLAND).with_values({"analysis.segments": 50})
    design_speed = 125.0
    prob = build_problem(case, design_speed)
    prob.setup()
    prob.run_driver()
    print(f"design speed {design_speed} m/s, required U_F ≥ {MARGIN * design_speed:.2f} m/s")
    print(f"s_EI = {prob.get_val('s_EI')[0]:.4f}, s_GJ = {prob.get_val('s_GJ')[0]:.4f}, mass scale {prob.get_val('s_m')[0]:.4f}")
    print(f"wing mass {prob.get_val('wing_mass')[0]:.2f} kg, flutter speed {prob.get_val('flutter_speed')[0]:.2f} m/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
